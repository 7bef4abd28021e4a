#!/usr/bin/env python3
"""tools/behaviour-table's safety-case tables (issue 26): the judge's figures per run, pooled, and the
criteria of "Done when", with a stand-in for `cellguard judge` whose JSON the test chooses (simulate and
export are the real binary's, on runs of a few seconds).

Usage: behaviour_table_test.py TOOLS/behaviour-table BUILD/bin/cellguard
"""
import copy
import json
import os
import subprocess
import sys
import tempfile
import textwrap
import unittest

TABLE, CLI = (os.path.abspath(a) for a in sys.argv[1:3])
ROOT = os.path.dirname(os.path.dirname(TABLE))
SCENARIO = os.path.join(ROOT, 'config/scenarios/walk-by.yaml')
CONFIG = os.path.join(ROOT, 'config/cellguard.yaml')

# What `cellguard judge --json` prints (docs/safety-case.md), for a log with the simulator's truth.
JUDGED = {
    'cycles': 750, 'duration_s': 3.0, 'truth': True, 'separation': True,
    'coverage': {'close_m': 0.25, 'near_m': 0.15, 'close_s': 4.0, 'close_medium_s': 3.0, 'close_seen_s': 2.0,
                 'close_seen_medium_s': 1.9, 'near_s': 1.0, 'near_high_s': 0.9, 'near_seen_s': 0.5,
                 'near_seen_high_s': 0.44},
    'ssm': {'below_s': 1.25, 'worst_margin_m': -0.2, 'worst_at_s': 1.5, 'moving_s': 2.5},
    'contacts': [{'t_s': 1.0, 'end_s': 1.1, 'region': 'head', 'moving': True, 'approach_speed_mps': 0.05,
                  'limit_mps': 0.0, 'admissible': False},
                 {'t_s': 2.0, 'end_s': 2.1, 'region': 'arm', 'moving': True, 'approach_speed_mps': 0.5,
                  'limit_mps': 1.027, 'admissible': True}],
    'contacts_moving': 2, 'contacts_inadmissible': 1, 'head_contacts_moving': 1,
    'lunges': 1, 'lunges_per_min': 20.0, 'lunge_times_s': [0.5],
    'stops': [{'start_s': 0.2, 'end_s': 2.4, 'cause': 'minimum_range', 'cause_gone_s': 1.2, 'late': True}],
    'stops_late': 1, 'progress': {'low_medium_s': 2.0, 'task_advance_s': 1.5}, 'presence_limited_s': 0.5,
    'log': 'x', 'parameters': {'stop_clear_s': 1.0},
}
EMPTY = dict(copy.deepcopy(JUDGED), contacts=[], contacts_moving=0, contacts_inadmissible=0,
             head_contacts_moving=0, lunges=0, lunges_per_min=0.0, lunge_times_s=[], stops=[], stops_late=0,
             progress={'low_medium_s': 3.0, 'task_advance_s': 3.0}, presence_limited_s=0.0)
EMPTY['coverage'] = {k: 0.0 if k.endswith('_s') else v for k, v in JUDGED['coverage'].items()}
NO_TRUTH = dict(copy.deepcopy(JUDGED), truth=False, contacts=None, contacts_moving=None,
                contacts_inadmissible=None, head_contacts_moving=None,
                ssm={k: None for k in JUDGED['ssm']})
for key in ('close_seen_s', 'close_seen_medium_s', 'near_seen_s', 'near_seen_high_s'):
    NO_TRUTH['coverage'][key] = None

# Simulate and export go to the real binary; judge prints DIR/empty.json or DIR/people.json by the log's
# name (exit code in DIR/rc, if there) and notes its arguments.
FAKE = textwrap.dedent('''\
    #!/usr/bin/env python3
    import os, sys
    d = os.environ['FAKE_JUDGE_DIR']
    if sys.argv[1:2] != ['judge']:
        os.execv(os.environ['REAL_CLI'], [os.environ['REAL_CLI']] + sys.argv[1:])
    if '--help' in sys.argv:
        sys.exit(int(open(os.path.join(d, 'help_rc')).read()) if os.path.exists(os.path.join(d, 'help_rc')) else 0)
    with open(os.path.join(d, 'calls'), 'a') as f:
        f.write(' '.join(sys.argv[1:]) + '\\n')
    kind = 'empty' if '.empty.' in os.path.basename(sys.argv[2]) else 'people'
    with open(os.path.join(d, kind + '.json')) as f:
        print(f.read())
    sys.exit(int(open(os.path.join(d, 'rc')).read()) if os.path.exists(os.path.join(d, 'rc')) else 0)
''')


class BehaviourTable(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory(prefix='behaviour-table-test.')
        self.d = self.dir.name
        self.fake = os.path.join(self.d, 'fake-cellguard')
        with open(self.fake, 'w') as f:
            f.write(FAKE)
        os.chmod(self.fake, 0o755)

    def tearDown(self):
        self.dir.cleanup()

    def judge_prints(self, empty, people):
        for name, j in (('empty', empty), ('people', people)):
            with open(os.path.join(self.d, name + '.json'), 'w') as f:
                json.dump(j, f)

    def run_table(self, scenario=SCENARIO, *extra):
        env = dict(os.environ, FAKE_JUDGE_DIR=self.d, REAL_CLI=CLI)
        done = subprocess.run([TABLE, '--cli', CLI, '--judge-cli', self.fake, '--duration', '2', '--seeds', '3',
                               '--config', CONFIG, *extra, scenario], env=env, capture_output=True, text=True,
                              timeout=300)
        return done.returncode, done.stdout, done.stderr

    @staticmethod
    def row(out, first_cell, after):
        """The cells of the first table row starting with first_cell after the line containing `after`."""
        lines = out.splitlines()
        start = next(i for i, l in enumerate(lines) if after in l)
        for line in lines[start:]:
            cells = [c.strip() for c in line.strip().strip('|').split('|')]
            if cells and cells[0] == first_cell:
                return cells
        raise AssertionError(f'no row {first_cell!r} after {after!r}:\n{out}')

    def criterion(self, out, text):
        return self.row(out, text, 'Issue 26, "Done when"')

    def test_figures_per_run_and_pooled(self):
        self.judge_prints(EMPTY, JUDGED)
        rc, out, err = self.run_table()
        self.assertEqual(rc, 0, err)
        # The existing table keeps its columns (the README and other scripts quote them).
        self.assertIn('| scenario | seed | empty: % time above low | empty: protective stops | empty: task progress '
                      '(%) | people: min separation (m) |', out)
        # Both runs judged, with the configuration simulate had.
        with open(os.path.join(self.d, 'calls')) as f:
            calls = f.read().splitlines()
        self.assertEqual(len(calls), 2, calls)
        for call in calls:
            self.assertIn('--json', call)
            self.assertIn(f'--config {CONFIG}', call)
        cells = self.row(out, 'walk-by', 'Safety case')
        self.assertEqual(cells[1], '3')
        self.assertEqual(cells[2], '75.0 (of 4.00 s)')   # coverage 3.0 of 4.0 s, seen or not
        self.assertEqual(cells[3], '95.0 (of 2.00 s)')   # seen close 1.9 of 2.0 s
        self.assertEqual(cells[4], '88.0 (of 0.50 s)')   # seen near 0.44 of 0.5 s
        self.assertEqual(cells[5], '1.25 of 2.5, -0.200 at 1.50 s')
        self.assertTrue(cells[6].startswith('2, 1, 1 (head at 1.00 s'), cells[6])
        self.assertEqual(cells[7], '20.00')
        self.assertEqual(cells[8], '0; 1 of 1')
        self.assertEqual(cells[9], '75.0')                # (1.5 / 2.0) against (3.0 / 3.0)
        self.assertEqual(cells[10], '0.00; 0.50')
        pooled = self.row(out, '**all 1 runs**', 'Safety case')
        self.assertEqual(pooled[2:5], cells[2:5])

        # Criteria: the boundaries (95 % seen close is met, 88 % seen near is not, 75 % progress is met).
        self.assertEqual(self.criterion(out, 'seen < 0.25 m at medium or above less than 95 % of that time')[1],
                         '0 of 1')
        near = self.criterion(out, 'seen < 0.15 m at high or stop less than 90 % of that time')
        self.assertEqual(near[1], '1 of 1')
        self.assertTrue(near[3].startswith('walk-by/3 (88.0 %'), near)
        self.assertEqual(self.criterion(out, 'progress at low/medium below 75 % of the empty run\'s')[1], '0 of 1')
        self.assertEqual(self.criterion(out, 'a head contact while the robot moves (all runs)')[1], '1 of 1')
        # The arm contact is below its limit; the head's is counted by its own row.
        self.assertEqual(self.criterion(out, 'a contact above its region\'s limit while the robot moves (all '
                                             'runs)')[1], '0 of 1')
        self.assertEqual(self.criterion(out, 'named scenario: a contact (moving or not)')[1], '1 of 1')
        late = self.criterion(out, 'a stop clearing later than stop_clear + 0.1 s after its cause went (empty '
                                   'and people)')
        self.assertEqual(late[1], '1 of 1')
        self.assertIn('+0.20 s after stop_clear', late[3])  # ended 2.4 s, cause gone 1.2 s, stop_clear 1.0 s

    def test_empty_cell_and_random_scenarios(self):
        # The presence limit in the empty cell is a miss; a random scenario is not held to "no contact at
        # all", only to none above the limit while moving.
        self.judge_prints(dict(EMPTY, presence_limited_s=0.25), dict(JUDGED, contacts=[
            dict(JUDGED['contacts'][1], region='torso', approach_speed_mps=0.5, limit_mps=0.368, admissible=False)],
            contacts_inadmissible=1, head_contacts_moving=0))
        scenario = os.path.join(self.d, 'random-9-001.yaml')
        with open(SCENARIO) as src, open(scenario, 'w') as f:
            f.write('# Written by tools/random-scenarios --seed 9 (number 1 of 1); the task of walk-by\n' + src.read())
        rc, out, err = self.run_table(scenario)
        self.assertEqual(rc, 0, err)
        self.assertEqual(self.criterion(out, 'empty cell: the presence limit engaged')[1], '1 of 1')
        self.assertEqual(self.criterion(out, 'named scenario: a contact (moving or not)')[1], '0 of 0')
        over = self.criterion(out, 'a contact above its region\'s limit while the robot moves (all runs)')
        self.assertEqual(over[1], '1 of 1')
        self.assertIn('torso at 2.00 s, 0.50 m/s against 0.37', over[3])
        self.assertEqual(self.row(out, 'random-9-001 (random)', 'Safety case')[0], 'random-9-001 (random)')

    def test_without_truth_reads_unknown(self):
        self.judge_prints(EMPTY, NO_TRUTH)
        rc, out, err = self.run_table()
        self.assertEqual(rc, 0, err)
        cells = self.row(out, 'walk-by', 'Safety case')
        self.assertEqual(cells[3:7], ['unknown'] * 4)
        seen = self.criterion(out, 'seen < 0.25 m at medium or above less than 95 % of that time')
        self.assertEqual(seen[1:3], ['0 of 0', '1'])

    def test_judge_failure_fails_the_run(self):
        self.judge_prints(EMPTY, JUDGED)
        with open(os.path.join(self.d, 'rc'), 'w') as f:
            f.write('2')
        rc, out, err = self.run_table()
        self.assertEqual(rc, 1, out)
        self.assertIn('judge failed (2)', out)

    def test_binary_without_judge(self):
        with open(os.path.join(self.d, 'help_rc'), 'w') as f:
            f.write('109')
        rc, out, err = self.run_table()
        self.assertEqual(rc, 0, err)
        self.assertIn('| walk-by | 3 |', out)
        self.assertNotIn('Safety case', out)
        self.assertIn('has no judge command', err)


if __name__ == '__main__':
    unittest.main(argv=sys.argv[:1])
