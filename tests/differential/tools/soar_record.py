#!/usr/bin/env python3
"""Record and check Soar 9.6.3 output for the differential agents (and the conformance ones).

This is the conformance suite's recorder (tests/conformance/tools/soar_record.py, which stays
as the shared suite has it) with `--root` and `after.txt` added.

usage: soar_record.py [--root DIR] record [NN-name ...]   run twice, compare, write expected.*
       soar_record.py [--root DIR] check  [NN-name ...]   re-run and compare with expected.*

SOAR (environment variable) is the Soar CLI binary; default: soar on the PATH.
--root names the suite's folder (default: the folder above this tool, tests/differential), so
the same tool checks tests/conformance (`--root ../conformance`).
A case folder with an `after.txt` (one Soar command a line) also gets `expected-after.txt`:
for each command, a run of the driver followed by that command alone, and what it printed
after the driver, under a `----- COMMAND` line.
Scratch copies go to the system temporary folder, under soar-conformance-scratch.
"""
import json, os, re, shutil, subprocess, sys, difflib, tempfile

SOAR = os.environ.get('SOAR', 'soar')
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCRATCH = os.path.join(tempfile.gettempdir(), 'soar-conformance-scratch')
WM_AGENTS = {'02-elaboration', '06-tie-justification', '08-opnochange-result', '18-older-forms'}
WM_CMD = 'print --depth 3 s1'

# Lines (or parts of lines) that depend on time, host or port.
MASKS = [
    (re.compile(r'using random port \d+'), 'using random port <PORT>'),
    (re.compile(r'Soar 9\.6\.3 on \S+ at .*$', re.M), 'Soar 9.6.3 on <HOST> at <DATE>'),
    (re.compile(r'\d+\.\d+ msec/'), '<T> msec/'),
    (re.compile(r'^(Kernel|Input fn|Outpt fn|Callbcks|Totals):.*$', re.M), r'\1: <TIMES>'),
    (re.compile(r'^ (Kernel|Total) +CPU Time:.*$', re.M), r' \1 CPU Time: <T>'),
]

def mask(text):
    for rx, rep in MASKS:
        text = rx.sub(rep, text)
    return text

def run(cwd, cmd='echo END'):
    p = subprocess.run([SOAR, '-n', '-s', 'run.soar', cmd], cwd=cwd,
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=600)
    if p.stderr:
        sys.stderr.write(f'[{cwd}] stderr: {p.stderr.decode(errors="replace")}\n')
    return p.stdout.decode('utf-8', errors='surrogateescape')

def agents(names):
    # A case is a folder NN-name with a driver (differential 34 gives its commands instead).
    all_ = sorted(d for d in os.listdir(ROOT) if re.match(r'\d\d-', d)
                  and os.path.isfile(os.path.join(ROOT, d, 'run.soar')))
    return [d for d in all_ if not names or d in names]

TRACE_RX = re.compile(r'^ *\d+: +(?:==>)?[OS]: .*$')

def head_end(out):
    i = out.index('Sourcing input file run.soar...\n') + len('Sourcing input file run.soar...\n')
    return i

def immediate_region(out):
    """Text printed while run.soar was being sourced (trace, writes, halt notices),
    i.e. before the accumulated command results, which start with srand's reply."""
    i = head_end(out)
    j = out.index('Random number generator seed set to 1', i)
    return out[i:j]

def writes_from_watch0(d):
    tmp = os.path.join(SCRATCH, 'watch0', d)
    if os.path.exists(tmp):
        shutil.rmtree(tmp)
    shutil.copytree(os.path.join(ROOT, d), tmp)
    rs = open(os.path.join(tmp, 'run.soar')).read()
    rs2 = re.sub(r'^watch 1$', 'watch 0', rs, flags=re.M)
    assert rs2 != rs, 'run.soar has no "watch 1" line'
    open(os.path.join(tmp, 'run.soar'), 'w').write(rs2)
    region = immediate_region(run(tmp))
    lines = region.split('\n')
    if lines and lines[0] == '':
        lines = lines[1:]
    drop = {'System halted.', 'Interrupt received.This Agent halted.'}
    lines = [l for l in lines if l not in drop]
    lines = without_messages(lines)
    while lines and lines[-1] == '':
        lines.pop()
    return lines

# Soar's own messages in the live output; a write that did not end its line has them glued
# to its end ("pausingInterrupt received.").
MESSAGE_STARTS = ('Warning:', 'Error:', 'WARNING:', 'Interrupt received.', 'Goal stack depth exceeded')
# The lines that follow the goal-depth message, and the empty line after them.
GOAL_DEPTH_LINES = ('Soar appears to be in an infinite loop.', 'Continuing to subgoal may cause Soar to',
                    'exceed the program stack of your system.')

def without_messages(lines):
    """The agent's writes: each line cut where a message of Soar's starts; lines that were
    only a message dropped, with the second line of the mixed-support warning."""
    kept = []
    after_mixed = after_error = False
    for line in lines:
        if line.rstrip() in GOAL_DEPTH_LINES:
            after_error = line.startswith('exceed')
            continue
        if after_mixed and line.startswith('Assigning '):
            after_mixed = False
            continue
        # An error ends its line, so the next write's (crlf) leaves an empty one.
        if after_error and line == '':
            after_error = False
            continue
        after_mixed = after_error = False
        cuts = [line.find(m) for m in MESSAGE_STARTS if m in line]
        if cuts:
            after_mixed = 'Operator elaborations mixed' in line
            after_error = line[min(cuts):].startswith('Error:')
            line = line[:min(cuts)]
            if not line:
                continue
        kept.append(line)
    return kept

def summarize(d, out):
    s = {}
    m = re.findall(r'^(\d+) decisions \(', out, re.M)
    s['decisions'] = int(m[-1]) if m else None
    m = re.findall(r'^(\d+) production firings \(', out, re.M)
    s['firings'] = int(m[-1]) if m else None
    m = re.findall(r'^(\d+) productions \((\d+) default, (\d+) user, (\d+) chunks\)\n   \+ (\d+) justifications', out, re.M)
    if m:
        s['productions'] = int(m[-1][0]); s['chunks'] = int(m[-1][3]); s['justifications'] = int(m[-1][4])
    else:
        s['chunks'] = None
    s['halted'] = 'This Agent halted.' in out
    s['runs'] = [{'decisions': int(a), 'firings': int(b)} for a, b in
                 re.findall(r'--> (\d+) decision cycles? executed\. (\d+) rules? fired\.', out)]
    s['rule_firings'] = dict(sorted((name, int(c)) for c, name in
                             re.findall(r'^ +(\d+):  (\S+)$', out, re.M)))
    s['output'] = writes_from_watch0(d)
    region = immediate_region(out)
    s['trace'] = [m.group(0) for m in map(TRACE_RX.match, without_messages(region.split('\n'))) if m]
    return s

AFTER_HEADER = '----- '

def after_commands(path):
    f = os.path.join(path, 'after.txt')
    if not os.path.exists(f):
        return []
    return [l.rstrip('\n') for l in open(f) if l.strip() and not l.startswith('#')]

def after_text(path, exp_prefix):
    """The replies of after.txt's commands, each from its own run of the driver."""
    parts = []
    for cmd in after_commands(path):
        o1 = run(path, cmd); o2 = run(path, cmd)
        assert mask(o1) == mask(o2), f'{path}: run with {cmd!r} not deterministic'
        pre, reply = wm_part(o1)
        assert mask(pre) == mask(exp_prefix), f'{path}: prefix before {cmd!r} differs from expected.txt'
        parts.append(f'{AFTER_HEADER}{cmd}\n{mask(reply)}')
    return ''.join(parts)

def wm_part(out):
    k = out.rindex('\nTotal: ')
    k = out.index('\n', k + 1) + 1   # end of the Total line
    assert out[k] == '\n'
    return out[:k + 1], out[k + 1:]

def record(d):
    path = os.path.join(ROOT, d)
    o1 = run(path); o2 = run(path)
    if mask(o1) != mask(o2):
        print(f'{d}: NOT DETERMINISTIC')
        sys.stdout.writelines(difflib.unified_diff(mask(o1).splitlines(1), mask(o2).splitlines(1)))
        return False
    open(os.path.join(path, 'expected.txt'), 'w').write(o1)
    s = summarize(d, o1)
    if d in WM_AGENTS:
        w1 = run(path, WM_CMD); w2 = run(path, WM_CMD)
        assert mask(w1) == mask(w2), f'{d}: wm run not deterministic'
        pre, wm = wm_part(w1)
        assert mask(pre) == mask(o1[:-len('END\n')]), f'{d}: wm prefix differs from expected.txt'
        open(os.path.join(path, 'expected-wm.txt'), 'w').write(wm)
    if after_commands(path):
        open(os.path.join(path, 'expected-after.txt'), 'w').write(after_text(path, o1[:-len('END\n')]))
    with open(os.path.join(path, 'expected.json'), 'w') as f:
        json.dump(s, f, indent=1); f.write('\n')
    print(f"{d}: decisions={s['decisions']} firings={s['firings']} chunks={s['chunks']} "
          f"just={s.get('justifications')} halted={s['halted']} runs={s['runs']} "
          f"writes={len(s['output'])} trace={len(s['trace'])}")
    return True

def check(d):
    path = os.path.join(ROOT, d)
    ok = True
    o = run(path)
    exp = open(os.path.join(path, 'expected.txt')).read()
    if o == exp:
        print(f'{d}: expected.txt identical byte-for-byte')
    elif mask(o) == mask(exp):
        print(f'{d}: expected.txt identical except masked timing/port/date lines')
    else:
        ok = False
        print(f'{d}: expected.txt DIFFERS')
        sys.stdout.writelines(difflib.unified_diff(mask(exp).splitlines(1), mask(o).splitlines(1)))
    s = summarize(d, o)
    js = json.load(open(os.path.join(path, 'expected.json')))
    if s != js:
        ok = False; print(f'{d}: expected.json DIFFERS')
    if d in WM_AGENTS:
        pre, wm = wm_part(run(path, WM_CMD))
        if wm != open(os.path.join(path, 'expected-wm.txt')).read():
            ok = False; print(f'{d}: expected-wm.txt DIFFERS')
        else:
            print(f'{d}: expected-wm.txt identical')
    if after_commands(path):
        if after_text(path, exp[:-len('END\n')]) != open(os.path.join(path, 'expected-after.txt')).read():
            ok = False; print(f'{d}: expected-after.txt DIFFERS')
        else:
            print(f'{d}: expected-after.txt identical')
    return ok

if __name__ == '__main__':
    args = sys.argv[1:]
    if args[:1] == ['--root']:
        ROOT = os.path.abspath(args[1]); args = args[2:]
    mode = args[0]; names = args[1:]
    res = [(record if mode == 'record' else check)(d) for d in agents(names)]
    sys.exit(0 if all(res) else 1)
