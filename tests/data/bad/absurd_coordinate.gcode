; filament_diameter = 1.75
M83
G1 X0 Y0
G1 X2000000 Y0 E1
