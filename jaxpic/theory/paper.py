"""The paper's numbers (Cable, Tajima & Umegaki 1992, §III) and the theory's defaults."""

PAPER_MEASURED = 0.033
"""The paper's measured m = 1 growth rate, from √KE, in units of c_s/Δ."""
PAPER_CLASSICAL = 0.054
"""The paper's "classical value": sqrt(A g k) for the sharp interface, infinite depth, m = 1."""
PAPER_RHO1 = 3.0
"""Density of the light (lower) fluid, particles per cell."""
PAPER_RHO2 = 12.3
"""Density of the heavy (upper) fluid, particles per cell."""
PAPER_Y_INT = 32.0
"""Centre of the interface, cells."""
PAPER_Y_SIZE = 4.0
"""Thickness parameter of the tanh interface, cells."""
PAPER_LX = 64.0
"""Periodic length in x, cells."""
PAPER_LY = 64.0
"""Height between the walls, cells."""
PAPER_G = 0.05
"""Gravitational acceleration (pointing −y), c_s²/Δ."""

DEFAULT_GAMMA = 5.0 / 3.0
"""Default adiabatic index of the gas (the paper does not give one)."""
DEFAULT_PM_TOP = 24.0
"""Default magnetic pressure B_z²/8π at the top wall (units ρ̄ c_s² with c_s = 1 at ρ̄), the
same default as the Rayleigh–Taylor scene's.

About the weight of the whole column (g ∫ρ dy = 24.5). With the paper's profile (γgas = 5/3)
the fast speed then lies in 2.30–6.24 c_s, and bulk convection grows at most at
max g/c = 0.022 (its k → ∞ bound; 0.015 at m = 1), against 0.048 for the m = 1 interface mode
(see :func:`paper_table`). pm_top = 0 lets the bulk reach 0.043, close to the interface rate;
pm_top = 10 gives 0.029 with c in 1.73–5.44."""
DEFAULT_N = 2000
"""Default number of grid intervals on [0, Ly] for the diffuse solvers."""
