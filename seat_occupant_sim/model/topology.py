"""Which body is which and what joins what: the reconstructed Fig. 1 of Muksian & Nash (1974).

The paper's diagram is lost; the model spec fixes the joins (docs/model.md, "Topology"). The
viscera form one column from the pelvis up to the rib cage, and the top of that column (the
upper thoracic element) hangs from the torso or the back (``thorax_anchor``). The code keeps the joins here, the coefficients in the
presets, so a preset cannot silently change the topology.
"""

BODY_NAMES = ('head', 'back', 'torso', 'thorax', 'diaphragm', 'abdomen')
HEAD, BACK, TORSO, THORAX, DIAPHRAGM, ABDOMEN = range(6)
PELVIS = -1
"""Index standing for the pelvis (with the legs): it follows the seat, its motion is the input."""

THORAX_ANCHORS = ('torso', 'back')

ELEMENT_JOINS: dict[str, tuple[int, int | None]] = {
    'cervical_spine': (HEAD, BACK),                # Table 2 row j=1
    'thoracolumbar_spine': (BACK, PELVIS),         # j=2, with the pelvic stiffness
    'costovertebral': (TORSO, BACK),               # j=3
    'thoracic_viscera_upper': (THORAX, None),      # j=4, lower end = the thorax anchor
    'thoracic_viscera_lower': (THORAX, DIAPHRAGM),  # j=4
    'abdominal_viscera_upper': (DIAPHRAGM, ABDOMEN),  # j=6
    'abdominal_viscera_lower': (ABDOMEN, PELVIS),  # j=6
}
ELEMENT_NAMES = tuple(ELEMENT_JOINS)

FRICTION_BODIES = (BACK, TORSO)
"""Coulomb friction acts between the back and the torso (the rib-vertebra gliding joints)."""
HEARTBEAT_BODY = THORAX
DIAPHRAGM_BODY = DIAPHRAGM


def element_joins(name: str, thorax_anchor: str) -> tuple[int, int]:
    """Bodies (a, b) an element joins; b may be PELVIS. The force on a is -f(z_a - z_b)."""
    a, b = ELEMENT_JOINS[name]
    if b is None:
        b = BODY_NAMES.index(thorax_anchor)
    return a, b
