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
