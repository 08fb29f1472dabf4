"""``seat-occupant sweep | response | modes``: the paper's experiment and the linear analysis.

CSV columns are a contract other tools read: ``frequency_hz,head,back,torso,thorax,diaphragm,
abdomen``, plus ``<body>_phase_deg`` columns for the fundamental ratio (or response --phase),
and with ``sweep --seat NAME`` (the sinusoid at the seat's floor; the ARs above are over the
seat surface) ``seat_over_floor`` (the seat's transmissibility) and ``<body>_over_floor``.
Heavy imports (numba through the model kernels, matplotlib) happen inside the handlers, so the
other sub-commands do not pay for them.
"""

import argparse
import math
import os
import sys
import threading
from collections.abc import Sequence

from seat_occupant_sim.model import BODY_NAMES, ParameterError
from seat_occupant_sim.model.options import model_from_options, read_config_options

DEFAULT_FREQS = '1:30:1'
MAX_FREQUENCIES = 10000
UNSTABLE_MARK = 'UNSTABLE STEP (--allow-unstable), figures meaningless'


def parse_freqs(text: str) -> list[float]:
    """'START:STOP:STEP' (STOP included), 'a,b,c' or one number; Hz, each > 0."""
    try:
        if ':' in text:
            start, stop, step = (float(v) for v in text.split(':'))
            if not (step > 0 and stop >= start):
                raise ValueError
            count = math.floor((stop - start) / step + 1e-9) + 1
            if count > MAX_FREQUENCIES:
                raise argparse.ArgumentTypeError(f'{count} frequencies, at most '
                                                 f'{MAX_FREQUENCIES}')
            freqs = [start + k * step for k in range(count)]
        else:
            freqs = [float(v) for v in text.split(',')]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f'{text!r}: use START:STOP:STEP (e.g. 1:30:1), a list 1,5,12 or one number') from None
    if not freqs or not all(math.isfinite(f) and f > 0 for f in freqs):
        raise argparse.ArgumentTypeError(f'{text!r}: frequencies must be finite and > 0 Hz')
    return freqs


def _model_args(parser: argparse.ArgumentParser, preset_default: str | None = None) -> None:
    source = parser.add_mutually_exclusive_group()
    source.add_argument('--config', metavar='FILE',
                        help='node YAML (ROS params file) or plain YAML with model:/integration:')
    source.add_argument('--preset', metavar='NAME', default=preset_default,
                        help='preset of config/presets (or a preset .yaml path); default '
                             f'{preset_default or "muksian_nash_1974"}')
    parser.add_argument('--thorax-anchor', choices=('torso', 'back'),
                        help='body the thoracic viscera hang from (default torso)')


def _step_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('--friction', choices=('tanh', 'karnopp', 'signum'),
                        help='back-torso friction law (default karnopp)')
    parser.add_argument('--no-heart', action='store_true',
                        help='switch off the heart-paced forces: heartbeat and diaphragm')
    parser.add_argument('--dt', type=float,
                        help='integration step, s (default 0 = auto: 1e-4 where the friction '
                             'law allows it, else 0.9 of its stable limit); a step above the '
                             'limit is refused')
    parser.add_argument('--allow-unstable', action='store_true',
                        help='run a --dt above the friction law\'s limit anyway; the CSV, '
                             'plot and messages then say the figures are meaningless')
    parser.add_argument('--method', choices=('rk4', 'rkgill'), help='integrator (default rk4)')


def _output_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('--freqs', type=parse_freqs, default=parse_freqs(DEFAULT_FREQS),
                        metavar='START:STOP:STEP',
                        help=f'seat frequencies, Hz, STOP included (default {DEFAULT_FREQS})')
    parser.add_argument('--csv', metavar='OUT.csv', help='write the table here (default stdout)')
    parser.add_argument('--plot', metavar='OUT.png', help='plot the six AR curves here')


def register(subparsers) -> None:
    """Add the sweep, response and modes sub-commands."""
    sweep = subparsers.add_parser(
        'sweep', help="the paper's experiment: ARs from a sinusoidal sweep",
        description='Each frequency from rest to steady state at G g (Muksian & Nash 1974); '
                    'acceleration ratio of each body to the seat. Defaults: the paper '
                    '(1:30:1 Hz, 1 g, peak AR).')
    _model_args(sweep)
    _step_args(sweep)
    _output_args(sweep)
    sweep.add_argument('--g', type=float, default=1.0, metavar='G',
                       help='peak seat acceleration in g (default 1)')
    sweep.add_argument('--ratio', choices=('peak', 'fundamental', 'rms'), default='peak',
                       help='AR definition (default peak, the paper\'s)')
    sweep.add_argument('--iso5982', action='store_true',
                       help='with --plot: draw the ISO 5982:2001 idealised seat-to-head '
                            'transmissibility (seated, 0.5-20 Hz) beside the head curve')
    sweep.add_argument('--jobs', type=int, default=min(2, os.cpu_count() or 1), metavar='N',
                       help='frequencies run on N threads at once (default %(default)s)')
    sweep.add_argument('--seat', metavar='NAME',
                       help='a seat under the pelvis (config/seats or a seat .yaml): the sinusoid '
                            'moves its floor (input.mounting floor); adds the seat\'s '
                            'transmissibility and the ARs over the floor')
    sweep.set_defaults(func=run_sweep_command)

    response = subparsers.add_parser(
        'response', help='exact frequency response of a linear preset',
        description='Steady-state AR of a linear model, solved in the frequency domain.')
    _model_args(response, preset_default='muksian_nash_1974_linear')
    _output_args(response)
    response.add_argument('--phase', action='store_true',
                          help='add <body>_phase_deg columns (body relative to seat)')
    response.add_argument('--linearised', action='store_true',
                          help='any preset, linearised about equilibrium (cubic terms dropped, '
                               'friction stuck when it has any): its small-motion response')
    response.set_defaults(func=run_response_command)

    modes = subparsers.add_parser(
        'modes', help='natural frequencies, damping ratios and mode shapes',
        description='The model linearised about static equilibrium.')
    _model_args(modes)
    modes.add_argument('--friction-limit', choices=('auto', 'stick', 'slip'), default='auto',
                       help='back-torso friction at small motion: stick (one body), slip '
                            '(dropped); auto sticks when the preset has friction')
    modes.set_defaults(func=run_modes_command)


def _load(args) -> tuple:
    values = read_config_options(args.config) if args.config else {}
    overrides = {
        'model.preset': args.preset,
        'model.thorax_anchor': args.thorax_anchor,
        'model.friction_model': getattr(args, 'friction', None),
        'integration.dt': getattr(args, 'dt', None),
        'integration.method': getattr(args, 'method', None),
    }
    values.update({k: v for k, v in overrides.items() if v is not None})
    if getattr(args, 'no_heart', False):
        values['model.heartbeat.enabled'] = values['model.diaphragm.enabled'] = False
    if getattr(args, 'allow_unstable', False):
        values['integration.allow_unstable'] = True
    if getattr(args, 'seat', None) is not None:
        values.update({'input.mounting': 'floor', 'seat.preset': args.seat})
    return model_from_options(values)


def _fail(command: str, error: Exception) -> int:
    print(f'seat-occupant {command}: error: {error}', file=sys.stderr)
    return 2


def _header(phase: bool) -> list[str]:
    return (['frequency_hz', *BODY_NAMES]
            + ([f'{b}_phase_deg' for b in BODY_NAMES] if phase else []))


def _write_csv(path: str | None, freqs, ratios, phases=None, unstable=(),
               over_floor=None) -> None:
    """The table; each reason in ``unstable`` goes first as a '# ' comment line;
    ``over_floor``: (n, 7) the seat surface and the bodies over the floor (a seat)."""
    lines = [f'# {UNSTABLE_MARK}: {reason}' for reason in unstable]
    header = _header(phases is not None)
    if over_floor is not None:
        header += [f'{name}_over_floor' for name in ('seat', *BODY_NAMES)]
    lines.append(','.join(header))
    for i, f in enumerate(freqs):
        row = [f'{f:g}', *(f'{r:.6f}' for r in ratios[i])]
        if phases is not None:
            row += [f'{p:.3f}' for p in phases[i]]
        if over_floor is not None:
            row += [f'{r:.6f}' for r in over_floor[i]]
        lines.append(','.join(row))
    text = '\n'.join(lines) + '\n'
    if path is None:
        sys.stdout.write(text)
    else:
        with open(path, 'w') as out:
            out.write(text)
        print(f'wrote {len(freqs)} rows to {path}', file=sys.stderr)


def _import_matplotlib() -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.figure  # noqa: F401  (the import is the slow part)


def _plot(path: str, freqs: Sequence[float], ratios, title: str, ylabel: str,
          iso5982: bool = False) -> None:
    _import_matplotlib()
    from matplotlib.figure import Figure
    fig = Figure(figsize=(9, 5.5), layout='constrained')
    ax = fig.add_subplot()
    styles = ('o-', 's-', '^-', 'v--', 'D--', 'x--')
    for body, style, column in zip(BODY_NAMES, styles, range(len(BODY_NAMES))):
        ax.plot(freqs, [r[column] for r in ratios], style, label=body, markersize=4,
                linewidth=1.6)
    if iso5982:
        from seat_occupant_sim.model.iso5982 import band_frequencies, seat_to_head
        band = band_frequencies()
        ax.plot(band, abs(seat_to_head(band)), color='k', linewidth=2.2, alpha=0.6,
                label='ISO 5982 head (seated)')
    ax.axhline(1.0, color='0.6', linewidth=0.8)
    ax.set_xlabel('seat frequency (Hz)')
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.4)
    ax.set_xlim(min(freqs), max(freqs))
    ax.legend(title='body', ncols=2)
    fig.savefig(path, dpi=110)
    print(f'wrote plot to {path}', file=sys.stderr)


def run_sweep_command(args) -> int:
    """Run the experiment; CSV to --csv or stdout, plot to --plot."""
    import warnings

    from tqdm import tqdm

    from seat_occupant_sim.model.experiment import run_sweep
    from seat_occupant_sim.model.friction import (FrictionWarning, friction_warnings,
                                                  stable_step_limit)
    from seat_occupant_sim.contract import AUTO_STEP_S
    try:
        params, integration = _load(args)
    except (ParameterError, OSError) as error:
        return _fail('sweep', error)
    if args.iso5982 and not args.plot:
        return _fail('sweep', ValueError('--iso5982 is drawn on the --plot figure: give --plot'))
    # matplotlib's slow import overlaps the sweep, whose worker threads let the GIL go in
    # the compiled kernels; started once they run.
    loader = threading.Thread(target=_import_matplotlib, daemon=True)

    def progress(done: int, total: int) -> None:
        bar.update(1)
        if args.plot and loader.ident is None:
            loader.start()

    unstable = friction_warnings(params, integration)
    if integration.dt != AUTO_STEP_S and not unstable:
        print(f'integration step: {integration.dt:.4g} s ({params.friction.model} '
              f'friction allows at most {stable_step_limit(params):.4g} s)', file=sys.stderr)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter('always')
        with tqdm(total=len(args.freqs), desc='sweep', unit='freq', file=sys.stderr,
                  leave=False) as bar:
            try:
                result = run_sweep(params, integration, args.freqs, g=args.g, ratio=args.ratio,
                                   progress=progress, workers=args.jobs)
            except ValueError as error:
                return _fail('sweep', error)
    for warning in caught:
        if not issubclass(warning.category, FrictionWarning):  # said below, as the outputs do
            print(f'warning: {warning.message}', file=sys.stderr)
    for reason in unstable:
        print(f'warning: {UNSTABLE_MARK}: {reason}', file=sys.stderr)
    phases = result.phase_deg if args.ratio == 'fundamental' else None
    _write_csv(args.csv, result.frequency_hz, result.ratios, phases, unstable,
               result.floor_ratios)
    if args.plot:
        if loader.ident is None:
            loader.start()
        loader.join()
        forces = 'forces on' if params.heartbeat.enabled or params.diaphragm.enabled \
            else 'forces off'
        title = (f'{params.name}: {params.friction.model} friction, {forces}, {args.g:g} g, '
                 f'{integration.method} dt={integration.dt:.4g} s'
                 + ('' if params.seat is None else f', on {params.seat.name} (ARs over the '
                                                   'seat surface)'))
        if unstable:
            title += f'\n{UNSTABLE_MARK}'
        _plot(args.plot, list(result.frequency_hz), result.ratios, title,
              f'{args.ratio} AR (body / seat acceleration)', iso5982=args.iso5982)
    return 0


def run_response_command(args) -> int:
    """Exact frequency response of a linear model."""
    import numpy as np

    from seat_occupant_sim.model.linear import (NotLinearError, frequency_response,
                                                linearised_response)
    try:
        params, _ = _load(args)
        solve = linearised_response if args.linearised else frequency_response
        response = solve(params, args.freqs)
    except NotLinearError as error:
        return _fail('response', f'{error}; --linearised gives its small-motion response')
    except (ParameterError, OSError) as error:
        return _fail('response', error)
    ratios = np.abs(response)
    phases = np.degrees(np.angle(response)) if args.phase else None
    _write_csv(args.csv, args.freqs, ratios, phases)
    if args.plot:
        kind = 'linearised' if args.linearised else 'exact linear'
        _plot(args.plot, args.freqs, ratios, f'{params.name}: {kind} response',
              'AR = |a_body / a_seat|')
    return 0


def run_modes_command(args) -> int:
    """Table of the linearised modes."""
    from seat_occupant_sim.model.linear import linear_modes
    try:
        params, _ = _load(args)
    except (ParameterError, OSError) as error:
        return _fail('modes', error)
    modes = linear_modes(params, args.friction_limit)
    print(f'{params.name} linearised about equilibrium (friction: {modes.friction}; '
          'shapes scaled to largest = 1)')
    print(f'{"mode":>4} {"f_n Hz":>8} {"zeta":>7}  ' + ' '.join(f'{b:>9}' for b in BODY_NAMES))
    for r, (f, zeta) in enumerate(zip(modes.frequency_hz, modes.damping_ratio)):
        shape = ' '.join(f'{v:9.3f}' for v in modes.shapes[:, r])
        print(f'{r + 1:>4} {f:8.3f} {zeta:7.3f}  {shape}')
    print(f'modal damping coupling (largest off-diagonal / diagonal): {modes.coupling:.2f}')
    poles = ', '.join(f'{z.real:.1f}{z.imag:+.1f}j' for z in modes.eigenvalues
                      if z.imag >= 0)
    print(f'damped eigenvalues (1/s, upper half-plane): {poles}')
    return 0
