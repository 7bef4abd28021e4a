#pragma once
// `cellguard view LOG [--listen ADDR:PORT] [--speed X] [--start T] [--paused] [--config FILE]`: the live
// view's server (docs/view.md) fed from a recorded cycle log in real time (times --speed), with play,
// pause and seek from the page. Bad input: one line, exit 2.

namespace CLI {
class App;
}

namespace cellguard::tools {

void add_view_command(CLI::App& app);

}  // namespace cellguard::tools
