# Cessna 172P, as JSBSim's c172p model trims straight and level at 95 KTAS, 3000 ft, 1880 lb
# (shared/docs/jsbsim-notes.md: C_L = L/(qS) = 0.384, C_D = D/(qS) = 0.0414).
# The drag coefficient is referred to the wing area, so the frontal area A is set equal to S:
# then the paper's D = 1/2 rho V^2 A C_D is JSBSim's drag at that trim.
name: Cessna 172P
mass: 1880 lb
wing_area: 174 ft^2
lift_coefficient: 0.384
drag_coefficient: 0.0414
frontal_area: 174 ft^2
# The point-mass model's lift curve and drag polar, from the same JSBSim trims at 3000 ft
# (jsbsim-notes.md): C_L = 0.347, 0.384, 0.428 at alpha = 0.74, 1.19, 1.72 deg give the slope
# 4.74 /rad and the zero-lift angle -3.46 deg; the fit over 70-120 KTAS gives C_D = 0.0295 + 0.0855 C_L^2.
# C_L,max 1.47 is the peak of c172p.xml's CLwbh table (clean wing, alpha 16 deg).
lift_slope: 4.736 /rad
zero_lift_angle: -3.46 deg
max_lift_coefficient: 1.47
zero_lift_drag_coefficient: 0.0295
induced_drag_factor: 0.0855
