#pragma once
// The --watch loop of the commands that show the running daemon's state: once, or once a second on
// absolute times (the updates do not drift) for `count` updates (0: until Ctrl-C). On a terminal each text
// update redraws the screen; otherwise updates are separated by an empty line, and JSON is one object a
// line.

#include <unistd.h>

#include <chrono>
#include <functional>
#include <iostream>
#include <thread>

namespace cellguard::tools {

// `show(clear_screen)` prints one update.
inline void show_each_second(bool watch, int count, bool json, const std::function<void(bool)>& show) {
  if (!watch) {
    show(false);
    return;
  }
  const bool terminal = ::isatty(STDOUT_FILENO) == 1;
  auto next = std::chrono::steady_clock::now();
  for (int shown = 0; count == 0 || shown < count; ++shown) {
    if (shown > 0) std::this_thread::sleep_until(next);
    show(terminal && !json);
    if (!terminal && !json && (count == 0 || shown + 1 < count)) std::cout << '\n';
    next += std::chrono::seconds(1);
  }
}

}  // namespace cellguard::tools
