"""The scan's numpy path over runs of equal-length message records finds exactly the records
mcap's own reader finds, however topics of equal and unequal sizes interleave."""

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap.writer import Writer

from seat_occupant_sim.bag.scan import McapScan, message_table

PATTERNS = {
    'one long run': ['a'] * 3000,
    'two topics of one size alternate': ['a', 'b'] * 500,
    'runs broken by other sizes': (['a'] * 40 + ['c'] + ['b'] * 9 + ['d']) * 30,
    'short runs': (['a'] * 7 + ['c']) * 100,
}
SIZES = {'a': 100, 'b': 100, 'c': 57, 'd': 300}


def write(path, pattern):
    with open(path, 'wb') as stream:
        writer = Writer(stream, chunk_size=20_000)
        writer.start()
        schema = writer.register_schema('raw', 'none', b'')
        ids = {name: writer.register_channel(f'/{name}', 'raw', schema) for name in SIZES}
        rng = np.random.default_rng(1)
        for k, name in enumerate(pattern):
            writer.add_message(ids[name], log_time=k, publish_time=k, sequence=k,
                               data=rng.bytes(SIZES[name]))
        writer.finish()
    return ids


@pytest.mark.parametrize('pattern', PATTERNS.values(), ids=PATTERNS.keys())
@pytest.mark.parametrize('topics', [('a',), ('b', 'c'), ('a', 'b', 'c', 'd')])
def test_the_scan_finds_what_mcap_reads(tmp_path, pattern, topics):
    path = tmp_path / 'log.mcap'
    ids = write(path, pattern)
    wanted = {ids[t] for t in topics}
    with open(path, 'rb') as stream:
        expected = [(m.channel_id, m.log_time, m.data)
                    for _, _, m in make_reader(stream).iter_messages()
                    if m.channel_id in wanted]
    scan = McapScan(path)
    found = []
    for batch in scan.batches(wanted):
        table = message_table(batch)
        for channel, log_time, start, size in zip(table.channel_id, table.log_time,
                                                  table.payload_start, table.payload_size):
            found.append((int(channel), int(log_time), batch.buffer[start:start + size]))
    assert scan.problems == []
    assert found == expected
