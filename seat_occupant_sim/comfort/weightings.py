"""Analogue frequency weightings of ISO 2631-1:1997 Annex A and ISO 2631-4:2001 (Wb).

Each weighting is the product of four rational transfer functions in s = j·2πf:

    band-limiting high pass   H_h = s² / (s² + ω1·s/Q1 + ω1²),               Q1 = 1/√2
    band-limiting low pass    H_l = ω2² / (s² + ω2·s/Q2 + ω2²),              Q2 = 1/√2
    a-v transition            H_t = (1 + s/ω3) / (1 + s/(Q4·ω4) + s²/ω4²)
    upward step               H_s = (ω5/ω6)² · (1 + s/(Q5·ω5) + s²/ω5²)
                                            / (1 + s/(Q6·ω6) + s²/ω6²)

times a gain (1.024 for Wb, else 1). An infinite corner frequency drops the factor it
belongs to (f3 = inf: no transition zero; f4 = inf: no transition; f5 = f6 = inf: no step).
Keeping the sections apart is what lets the digital realisation treat each one on its own.
"""

from dataclasses import dataclass
import math

import numpy as np

Q_BAND = 1.0 / math.sqrt(2.0)
INF = math.inf


@dataclass(frozen=True)
class WeightingParameters:
    """Corner frequencies (Hz) and quality factors of one weighting (ISO 2631-1 Table A.2)."""

    name: str
    use: str
    f1: float
    f2: float
    f3: float
    f4: float
    q4: float
    f5: float = INF
    q5: float = 1.0
    f6: float = INF
    q6: float = 1.0
    gain: float = 1.0


PARAMETERS: dict[str, WeightingParameters] = {p.name: p for p in (
    WeightingParameters('Wk', 'z-axis, seat surface, standing, feet (ISO 2631-1)',
                        0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
    WeightingParameters('Wd', 'x- and y-axis, seat surface, standing (ISO 2631-1)',
                        0.4, 100.0, 2.0, 2.0, 0.63),
    WeightingParameters('Wf', 'z-axis, motion sickness (ISO 2631-1)',
                        0.08, 0.63, INF, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80),
    WeightingParameters('Wc', 'x-axis, seat back (ISO 2631-1)',
                        0.4, 100.0, 8.0, 8.0, 0.63),
    WeightingParameters('We', 'rotational, seat surface (ISO 2631-1)',
                        0.4, 100.0, 1.0, 1.0, 0.63),
    WeightingParameters('Wj', 'x-axis under the head, recumbent (ISO 2631-1)',
                        0.4, 100.0, INF, INF, 1.0, 3.75, 0.91, 5.32, 0.91),
    WeightingParameters('Wb', 'z-axis, rail vehicles (ISO 2631-4)',
                        0.4, 100.0, 16.0, 16.0, 0.55, 2.5, 0.90, 4.0, 0.95, 1.024),
)}

WEIGHTINGS: tuple[str, ...] = tuple(PARAMETERS)

#: Frequency range (Hz) each weighting is evaluated over: 0.5-80 Hz for health, comfort and
#: perception (ISO 2631-1 clause 1), 0.1-0.5 Hz for motion sickness (Wf).
EVALUATION_BANDS: dict[str, tuple[float, float]] = {
    name: ((0.1, 0.5) if name == 'Wf' else (0.5, 80.0)) for name in PARAMETERS}


def parameters(name: str) -> WeightingParameters:
    """Parameters of a weighting by name; ValueError names the known ones."""
    try:
        return PARAMETERS[name]
    except KeyError:
        raise ValueError(
            f'unknown weighting {name!r}; known: {", ".join(WEIGHTINGS)}') from None


@dataclass(frozen=True)
class AnalogueSection:
    """One factor b(s)/a(s) of a weighting, polynomials in s (highest power first).

    ``f_ref`` is the frequency (Hz) where the bilinear transform is prewarped to be exact.
    """

    label: str
    b: tuple[float, ...]
    a: tuple[float, ...]
    f_ref: float


def analogue_sections(name: str) -> tuple[AnalogueSection, ...]:
    """The weighting as a cascade of analogue sections; the overall gain is in the last one."""
    p = parameters(name)
    w = {k: 2.0 * math.pi * getattr(p, k) for k in ('f1', 'f2', 'f3', 'f4', 'f5', 'f6')}
    sections = [
        AnalogueSection('high pass', (1.0, 0.0, 0.0),
                        (1.0, w['f1'] / Q_BAND, w['f1'] ** 2), p.f1),
        AnalogueSection('low pass', (w['f2'] ** 2,),
                        (1.0, w['f2'] / Q_BAND, w['f2'] ** 2), p.f2),
    ]
    if math.isfinite(p.f4):
        # (1 + s/ω3)/(1 + s/(Q4ω4) + s²/ω4²), scaled to a monic denominator.
        numerator = (w['f4'] ** 2 / w['f3'], w['f4'] ** 2) if math.isfinite(p.f3) \
            else (w['f4'] ** 2,)
        sections.append(AnalogueSection(
            'a-v transition', numerator, (1.0, w['f4'] / p.q4, w['f4'] ** 2), p.f4))
    if math.isfinite(p.f5):
        # (ω5/ω6)²·(ω5² + ω5 s/Q5 + s²)/ω5² / ((ω6² + ω6 s/Q6 + s²)/ω6²) = monic ratio.
        sections.append(AnalogueSection(
            'upward step', (1.0, w['f5'] / p.q5, w['f5'] ** 2),
            (1.0, w['f6'] / p.q6, w['f6'] ** 2), math.sqrt(p.f5 * p.f6)))
    last = sections[-1]
    sections[-1] = AnalogueSection(last.label, tuple(p.gain * c for c in last.b), last.a,
                                   last.f_ref)
    return tuple(sections)


def weighting_response(name: str, f_hz: np.ndarray) -> np.ndarray:
    """Complex analogue response W(j·2πf) of a weighting at the frequencies f_hz (Hz)."""
    s = 2j * math.pi * np.asarray(f_hz, dtype=float)
    response = np.ones_like(s)
    for section in analogue_sections(name):
        response *= np.polyval(section.b, s) / np.polyval(section.a, s)
    return response


def weighting_magnitude(name: str, f_hz: np.ndarray) -> np.ndarray:
    """Analogue |W(f)| of a weighting (dimensionless) at the frequencies f_hz (Hz)."""
    return np.abs(weighting_response(name, f_hz))
