# Occupant: the seated subject of Bae & Kang, Shock and Vibration 2018, doi 10.1155/2018/1649180.
# Tables 1 (inertia, geometry) and 3 (optimised stiffness and damping), posture 12/111/100 deg (Section 2.3.1).
# SI units throughout (angles in radians); the paper's value and unit are in the comment beside each key.
# Every key is required; see seated_occupant/occupant/parameters.py (PARAMETER_TABLE) for ranges.

name: bae_kang_2018

lower_body_mass:               10.49                  # kg         paper m1 = 10.49 kg (Table 1)
trunk_mass:                    33.98                  # kg         paper m2 = 33.98 kg (Table 1)
head_mass:                     6.67                   # kg         paper m3 = 6.67 kg (Table 1)
lower_body_inertia:            0.23                   # kg m^2     paper J1 = 0.23 kg m^2 (Table 1)
trunk_inertia:                 2.05                   # kg m^2     paper J2 = 2.05 kg m^2 (Table 1)
head_inertia:                  0.03                   # kg m^2     paper J3 = 0.03 kg m^2 (Table 1)
lower_body_length:             0.5717                 # m          paper Lth = 571.70 mm (Table 1)
trunk_length:                  0.5986                 # m          paper Ltr = 598.60 mm (Table 1)
head_length:                   0.2171                 # m          paper Lh = 217.10 mm (Table 1)
seat_spring_1_position:        0.088                  # m          paper L1 = 88.00 mm (Table 1)
seat_spring_2_position:        0.4598                 # m          paper L2 = 459.80 mm (Table 1)
backrest_spring_3_position:    0.1                    # m          paper L3 = 100.00 mm (Table 1)
backrest_spring_4_position:    0.4789                 # m          paper L4 = 478.90 mm (Table 1)
lower_body_thickness:          0.1562                 # m          paper Lt1 = 156.20 mm (Table 1)
trunk_thickness:               0.224                  # m          paper Lt2 = 224.00 mm (Table 1)
seat_spring_1_stiffness:       66600.0                # N/m        paper k1 = 66.60 kN/m (Table 3)
seat_spring_2_stiffness:       66600.0                # N/m        paper k2 = 66.60 kN/m (Table 3)
backrest_spring_3_stiffness:   95540.0                # N/m        paper k3 = 95.54 kN/m (Table 3)
backrest_spring_4_stiffness:   95540.0                # N/m        paper k4 = 95.54 kN/m (Table 3)
hip_torsional_stiffness:       1420.0                 # N m/rad    paper kt1 = 1.42 kN m/rad (Table 3)
neck_torsional_stiffness:      1120.0                 # N m/rad    paper kt2 = 1.12 kN m/rad (Table 3)
seat_damper_1:                 890.0                  # N s/m      paper c1 = 0.89 kN s/m (Table 3)
seat_damper_2:                 890.0                  # N s/m      paper c2 = 0.89 kN s/m (Table 3)
backrest_damper_3:             940.0                  # N s/m      paper c3 = 0.94 kN s/m (Table 3)
backrest_damper_4:             940.0                  # N s/m      paper c4 = 0.94 kN s/m (Table 3)
hip_torsional_damper:          300.0                  # N m s/rad  paper ct1 = 0.30 kN m s/rad (Table 3)
neck_torsional_damper:         200.0                  # N m s/rad  paper ct2 = 0.20 kN m s/rad (Table 3)
seat_pan_angle:                0.20943951023931956  # rad        paper theta10 = 12 deg (Section 2.3.1)
backrest_angle:                1.9373154697137058  # rad        paper theta20 = 111 deg (Section 2.3.1)
head_angle:                    1.7453292519943295  # rad        paper theta30 = 100 deg (Section 2.3.1)
gravity:                       9.80665                # m/s^2      paper g = standard gravity

# Seat-pan contact: clipped_force (spring+damper force clipped at zero, default), gap (paper Section 4),
# or bilateral (linear two-sided springs).
contact_model: clipped_force
# Backrest: moving (with the seat floor, a vehicle seat; default here) or fixed (the paper's model).
backrest: moving
# Free lengths, which the paper does not give (docs/model.md section 2): equal_compression (the posture
# above is the static equilibrium with both seat-pan springs equally compressed, default) or
# unstressed_at_posture.
seat_preload: equal_compression
