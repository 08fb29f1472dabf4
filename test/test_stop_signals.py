"""A signal stops a spinning process cleanly, whatever the executor was doing.

rclpy's own handler shut the context down under a running executor: 14 of 40 such
processes raised from the spin (RCLError or RuntimeError from a take, a wait set or a
publish), and two nodes in one CI run exited with 1. With StopRequest none may (with
rclpy's handler put back inside it, 18 of these 20 broke).
"""

from helpers.processes import start_python

ROUNDS = 20


def test_a_signal_during_a_busy_spin_never_breaks_it():
    broken = []
    for _ in range(ROUNDS):
        process = start_python(['test/helpers/signal_during_spin.py'])
        output, _ = process.communicate(timeout=120)
        if process.returncode != 0:
            broken.append(output)
    assert not broken, f'{len(broken)} of {ROUNDS} processes broke; the first:\n{broken[0]}'
