#!/usr/bin/env python3
"""Record Soar 9.6.3's trace at watch levels 2 to 5 for the conformance and differential agents.

usage: soar_record_trace.py record|check [NN-name[:LEVEL] ...]

For each case NN-name of tests/conformance and tests/differential and each level the case is
recorded at (LEVELS below), the case's driver run.soar is copied with its `watch 1` line
turned into `watch LEVEL` and run by Soar; the text Soar printed while the driver was being
sourced (the trace and the agent's writes, before the replies of the driver's commands, which
Soar prints after the file) is cut to its first LINES lines and kept in
tests/trace-levels/NN-name.LEVEL.txt. tests/trace_levels.rs makes the same driver and compares
Tern's trace with it. Each driver is run twice and the runs compared.

SOAR (environment variable) is the Soar CLI binary (default: soar on the PATH); the stand-in
tools/soar_sml_cli.py over Soar's own Python bindings records the same text.
Scratch copies go to the system temporary folder, under soar-trace-scratch.
"""
import os, re, shutil, subprocess, sys, tempfile

SOAR = os.environ.get('SOAR', 'soar')
TESTS = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SUITES = ['conformance', 'differential']
OUT = os.path.join(TESTS, 'trace-levels')
SCRATCH = os.path.join(tempfile.gettempdir(), 'soar-trace-scratch')
LINES = 400
# Every case at level 5; a few at the levels below it, where lines are left out.
LEVELS = {'01-count': [2, 3, 4, 5], '09-substates': [2, 3, 4, 5], '20-gds-removal': [2, 3, 5]}
HEADER = 'Sourcing input file run.soar...\n'

def cases():
    found = []
    for suite in SUITES:
        root = os.path.join(TESTS, suite)
        for d in sorted(os.listdir(root)):
            if re.match(r'\d\d-', d) and os.path.isfile(os.path.join(root, d, 'run.soar')):
                found.append((suite, d))
    return found

def driver(text, level):
    out, n = re.subn(r'^watch 1$', f'watch {level}', text, flags=re.M)
    assert n >= 1, 'run.soar has no "watch 1" line'
    return out

def live_region(out):
    i = out.index(HEADER) + len(HEADER)
    j = out.find('Random number generator seed set to', i)
    if j < 0:
        j = out.rindex('\nTotal: ')
    return out[i:j]

def run(suite, d, level):
    tmp = os.path.join(SCRATCH, f'{d}.{level}')
    if os.path.exists(tmp):
        shutil.rmtree(tmp)
    shutil.copytree(os.path.join(TESTS, suite, d), tmp)
    path = os.path.join(tmp, 'run.soar')
    text = driver(open(path).read(), level)
    open(path, 'w').write(text)
    p = subprocess.run([SOAR, '-n', '-s', 'run.soar', 'echo END'], cwd=tmp,
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=600)
    text = live_region(p.stdout.decode('utf-8', errors='surrogateescape'))
    return ''.join(text.splitlines(True)[:LINES])

def main():
    mode, names = sys.argv[1], sys.argv[2:]
    os.makedirs(OUT, exist_ok=True)
    ok = True
    for suite, d in cases():
        for level in LEVELS.get(d, [5]):
            if names and d not in names and f'{d}:{level}' not in names:
                continue
            a = run(suite, d, level); b = run(suite, d, level)
            if a != b:
                print(f'{d} at {level}: NOT DETERMINISTIC'); ok = False; continue
            target = os.path.join(OUT, f'{d}.{level}.txt')
            if mode == 'record':
                open(target, 'w').write(a)
                print(f'{d} at {level}: {len(a.splitlines())} lines')
            else:
                same = os.path.exists(target) and open(target).read() == a
                print(f'{d} at {level}: {"identical" if same else "DIFFERS"}')
                ok = ok and same
    sys.exit(0 if ok else 1)

if __name__ == '__main__':
    main()
