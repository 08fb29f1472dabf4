"""Run a seat-occupant sub-command in this process and capture what it prints."""

import argparse

from seat_occupant_sim.cli import comfort_command, predict_command


def run_comfort(argv: list[str], capsys) -> tuple[int, str, str]:
    """``seat-occupant comfort ARGV``: (exit code, stdout, stderr)."""
    parser = argparse.ArgumentParser(prog='seat-occupant')
    comfort_command.register(parser.add_subparsers(dest='command', required=True))
    args = parser.parse_args(['comfort', *argv])
    code = args.func(args)
    out, err = capsys.readouterr()
    return code, out, err


def run_predict(argv: list[str], capsys) -> tuple[int, str, str]:
    """``seat-occupant predict ARGV``: (exit code, stdout, stderr)."""
    parser = argparse.ArgumentParser(prog='seat-occupant')
    predict_command.register(parser.add_subparsers(dest='command', required=True))
    args = parser.parse_args(['predict', *argv])
    code = args.func(args)
    out, err = capsys.readouterr()
    return code, out, err
