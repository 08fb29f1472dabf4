"""Seats shipped as YAML (config/seats/<name>.yaml), read strictly: what carries the pelvis when
the input is the floor (input.mounting floor). ``rigid`` is no file: the floor is the seat
surface, the model as with input.mounting seat.

Each value in a seat file carries its source in a comment (a paper, a standard's test seat,
or how it was derived from one), so a preset is never a number without an origin.
"""

from typing import Any

from seat_occupant_sim.model.params import ParameterError, SeatParams, SpringDamper
from seat_occupant_sim.model.presets import named_file, preset_dirs, read_yaml, require_keys

RIGID = 'rigid'
TOP_KEYS = ('name', 'description', 'pelvis_mass_kg', 'cushion', 'suspension')
COEFFICIENT_KEYS = ('k1', 'k3', 'c1', 'c3')
SUSPENSION_KEYS = ('frame_mass_kg', 'k1', 'k3', 'c1', 'c3', 'free_travel_m', 'end_stop')
END_STOP_KEYS = ('k1', 'c1')


def seat_names() -> tuple[str, ...]:
    """``rigid`` and the seats of config/seats, sorted."""
    names = {p.stem for d in preset_dirs('seats') if d.is_dir() for p in d.glob('*.yaml')}
    return (RIGID,) + tuple(sorted(names - {RIGID}))


def _spring(key: str, raw: Any) -> SpringDamper:
    """The spring and damper of a mapping whose keys were checked."""
    return SpringDamper(key, **{k: raw[k] for k in COEFFICIENT_KEYS})


def load_seat(name: str) -> SeatParams | None:
    """The seat ``name`` (or a path to a seat .yaml), checked; None for ``rigid``."""
    if name == RIGID:
        return None
    path = named_file('seat.preset', 'seat', name, 'seats', seat_names)
    raw = read_yaml(path)
    try:
        require_keys('seat', raw, TOP_KEYS)
        cushion = _spring('seat.cushion', require_keys('seat.cushion', raw['cushion'],
                                                       COEFFICIENT_KEYS))
        suspension = raw['suspension']
        if suspension is None:
            return SeatParams(str(raw['name']), raw['pelvis_mass_kg'], cushion)
        require_keys('seat.suspension', suspension, SUSPENSION_KEYS)
        stop = require_keys('seat.suspension.end_stop', suspension['end_stop'], END_STOP_KEYS)
        return SeatParams(str(raw['name']), raw['pelvis_mass_kg'], cushion,
                          frame_mass=suspension['frame_mass_kg'],
                          suspension=_spring('seat.suspension', suspension),
                          stop_k=stop['k1'], stop_c=stop['c1'],
                          free_travel=suspension['free_travel_m'])
    except ParameterError as error:
        raise ParameterError(f'{path.name}: {error}') from None


def seat_text(seat: dict) -> str:
    """One line of the seat under the pelvis (Simulator.seat_summary)."""
    text = f'seat under the pelvis: {seat["preset"]} (the input is the floor)'
    if seat['suspended']:
        text += (f'; suspension travel up to {1e3 * seat["max_travel_m"]:.1f} mm of '
                 f'+-{1e3 * seat["free_travel_m"]:.0f} mm free, '
                 f'{seat["end_stop_contacts"]} end-stop contacts')
    return text
