"""A log read ahead on its own thread: the same blocks in the same order, a reader's failure
after the blocks before it, and a consumer that stops early stops and closes the reader."""

import threading

import pytest

from seat_occupant_sim.read_ahead import read_ahead


def test_items_come_out_in_order_from_another_thread():
    threads = set()

    def blocks():
        for i in range(100):
            threads.add(threading.current_thread().name)
            yield i

    assert list(read_ahead(blocks(), depth=3, name='reader')) == list(range(100))
    assert threads == {'reader'}


def test_a_failure_of_the_reader_comes_after_the_items_read_before_it():
    def blocks():
        yield 1
        yield 2
        raise ValueError('truncated log')

    seen = []
    with pytest.raises(ValueError, match='truncated log'):
        for item in read_ahead(blocks(), depth=8):
            seen.append(item)
    assert seen == [1, 2]


def test_a_consumer_that_stops_early_stops_the_reader_and_closes_its_generator():
    produced, closed = [], threading.Event()

    def blocks():
        try:
            for i in range(10_000):
                produced.append(i)
                yield i
        finally:
            closed.set()

    ahead = read_ahead(blocks(), depth=2)
    assert [next(ahead) for _ in range(3)] == [0, 1, 2]
    ahead.close()                                 # what a `break` or an exception does
    assert closed.is_set()
    assert len(produced) <= 3 + 2 + 1             # taken, queued, one in the reader's hand
    assert not any(t.name == 'read_ahead' for t in threading.enumerate())
