#!/usr/bin/env python3
"""A stand-in for Soar 9.6.3's command-line interpreter, built on Soar's own Python bindings
(the `soar-sml` package, version 9.6.3: `pip install soar-sml==9.6.3`, in a virtual
environment if you like). It takes the arguments the recorder gives the real CLI,

    soar_sml_cli.py [-n] [-s FILE]... [COMMAND]...

sources each FILE, then runs each COMMAND, and prints what the CLI prints: the banner, the
live output (trace, writes) as it happens, and each command's reply after it. With neither
files nor commands it reads commands from stdin, one a line.

Checked against the conformance suite, from tests/differential,
`SOAR=$PWD/tools/soar_sml_cli.py python3 tools/soar_record.py --root ../conformance check`:
every recorded file reproduces except 16-parse-corner-cases/expected.txt, where the bindings
print the empty symbol as nothing instead of `||`.
"""

import sys

import soar_sml as sml

BANNER = (
    "Soar Command Line Interface 1.1\n"
    "Launching the Soar Cognitive Architecture...\n"
    "...created Soar kernel (v9.6.3) in current thread using random port 0\n"
    "...created agent #1 named 'soar'\n"
    "Soar CLI in single agent mode.  Use create <agent-name> to create another agent.\n"
)


def split_arguments(arguments):
    files, commands = [], []
    position = 0
    while position < len(arguments):
        word = arguments[position]
        if word == "-n":
            position += 1
        elif word == "-s" and position + 1 < len(arguments):
            files.append(arguments[position + 1])
            position += 2
        else:
            commands.append(word)
            position += 1
    return files, commands


def main():
    files, commands = split_arguments(sys.argv[1:])
    kernel = sml.Kernel.CreateKernelInCurrentThread(True)
    agent = kernel.CreateAgent("soar")
    sys.stdout.write(BANNER)

    def live(_event, _data, _agent, text):
        sys.stdout.write(text)
        sys.stdout.flush()

    agent.RegisterForPrintEvent(sml.smlEVENT_PRINT, live, None)
    for path in files:
        sys.stdout.write(f"Sourcing input file {path}...\n")
        sys.stdout.write(agent.ExecuteCommandLine(f"source {path}") + "\n")
    if not files and not commands:
        commands = sys.stdin.read().splitlines()
    for command in commands:
        reply = agent.ExecuteCommandLine(command)
        sys.stdout.write(reply)
        if reply and not reply.endswith("\n"):
            sys.stdout.write("\n")
        sys.stdout.flush()
    kernel.Shutdown()


if __name__ == "__main__":
    main()
