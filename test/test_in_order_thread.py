"""InOrderThread: jobs run in order; a failure reaches the producer, and the jobs after it
are handed to ``skipped`` (someone may be waiting on them), never lost in silence."""

import threading

import pytest

from seat_occupant_sim.in_order_thread import InOrderThread


def test_jobs_run_in_the_order_handed_over():
    ran = []
    thread = InOrderThread(ran.append, 2, 'test-order')
    for job in range(50):
        thread.submit(job)
    thread.drain()
    thread.stop()
    assert ran == list(range(50))


def test_the_jobs_after_a_failure_are_skipped_with_it():
    release = threading.Event()
    ran, skipped = [], []

    def run(job):
        release.wait(60)
        if job == 'bad':
            raise ValueError('a bad job')
        ran.append(job)
    thread = InOrderThread(run, 4, 'test-skip',
                           skipped=lambda job, error: skipped.append((job, str(error))))
    for job in ('first', 'bad', 'next', 'last'):
        thread.submit(job)            # all queued before the first runs
    release.set()
    with pytest.raises(ValueError, match='a bad job'):
        thread.drain()
    with pytest.raises(ValueError, match='a bad job'):
        thread.submit('after')        # the producer hears of it at its next hand-over
    thread.stop()
    assert ran == ['first']
    assert skipped == [('next', 'a bad job'), ('last', 'a bad job')]
