# Muksian & Nash (1974), "A model for the response of seated humans to sinusoidal
# displacements of the seat", J. Biomechanics 7: the high-damping set (Table 2 values
# in parentheses, "High C": about 50 % more damping, used to bracket the true values).
# SI units; the paper's imperial values are in the comments (1 lb = 4.4482216152605 N,
# 1 ft = 0.3048 m, 1 slug = 14.593903 kg; K1, C1 x 14.593903, K3, C3 x 157.08746).
# The joins of the elements are fixed by the code (model/topology.py), not by presets.
name: muksian_nash_1974_high_c
description: Muksian & Nash 1974, high damping (Table 2 in parentheses)

masses_kg:  # Table 1
  head: 5.428932        # 0.372 slug (12 lb)
  back: 6.800759        # 0.466 slug (15 lb)
  torso: 32.60278       # 2.234 slug (72 lb)
  thorax: 1.357233      # 0.093 slug (3 lb)
  diaphragm: 0.452411   # 0.031 slug (1 lb)
  abdomen: 5.895937     # 0.404 slug (13 lb)

elements:  # Table 2; k1 N/m, k3 N/m^3, c1 N s/m, c3 N s^3/m^3
  cervical_spine:  # head - back; row j=1
    k1: 52538.05        # 3600 lb/ft
    k3: 0.0             # 0 lb/ft^3
    c1: 5399.744        # 370 lb s/ft
    c3: 0.0             # 0 lb s^3/ft^3
  thoracolumbar_spine:  # back - pelvis (with the pelvic stiffness); row j=2
    k1: 52538.05        # 3600 lb/ft
    k3: 0.0             # 0 lb/ft^3
    c1: 5399.744        # 370 lb s/ft
    c3: 0.0             # 0 lb s^3/ft^3
  costovertebral:  # torso - back; row j=3
    k1: 52538.05        # 3600 lb/ft
    k3: 565514.9        # 3600 lb/ft^3
    c1: 5399.744        # 370 lb s/ft
    c3: 58122.36        # 370 lb s^3/ft^3
  thoracic_viscera_upper:  # thorax - thorax anchor (torso or back); row j=4
    k1: 875.6342        # 60 lb/ft
    k3: 9425.248        # 60 lb/ft^3
    c1: 437.8171        # 30 lb s/ft
    c3: 4712.624        # 30 lb s^3/ft^3
  thoracic_viscera_lower:  # thorax - diaphragm; row j=4
    k1: 875.6342        # 60 lb/ft
    k3: 9425.248        # 60 lb/ft^3
    c1: 437.8171        # 30 lb s/ft
    c3: 4712.624        # 30 lb s^3/ft^3
  abdominal_viscera_upper:  # diaphragm - abdomen; row j=6
    k1: 875.6342        # 60 lb/ft
    k3: 9425.248        # 60 lb/ft^3
    c1: 437.8171        # 30 lb s/ft
    c3: 4712.624        # 30 lb s^3/ft^3
  abdominal_viscera_lower:  # abdomen - pelvis; row j=6
    k1: 875.6342        # 60 lb/ft
    k3: 9425.248        # 60 lb/ft^3
    c1: 437.8171        # 30 lb s/ft
    c3: 4712.624        # 30 lb s^3/ft^3

friction:  # Coulomb friction between back and torso (the rib-vertebra gliding joints)
  force_n: 320.272      # 72 lb, the thoracic cage weight

heartbeat:  # ballistocardiographic force on the thorax, eq. (14); heart rate f4 from eq. (15)
  peak_base_n: 0.0      # peak = 0.024 f4 lb
  peak_per_hz_n: 0.1067573  # 0.024 lb per Hz of f4
  duration_heart_periods: 0.125  # 1/8 of the heart period, once every beat

diaphragm:  # diaphragm muscle force on the diaphragm, eq. (17), at f5 = f4 / 2
  peak_base_n: 4.448222 # peak = 1 + c f5 lb
  peak_per_hz_n: 4.448222  # c = 1 lb/Hz
  duration_heart_periods: 0.5  # half the heart period, once every 1/f5 (two beats)
