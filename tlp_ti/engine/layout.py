"""The array layout shared by the Taichi kernels, the numpy engine and the packing: column indices
and codes, plain Python integers (no Taichi here, so the numpy engine and the Dataset builder do
not need it).

Fields (Taichi fields with a capacity at least the batch's sizes, reused between
batches; all f64 unless stated; only rows 0..n_rows-1 are advanced):

  ``row_float[row, F_*]``, ``row_int[row, I_*]`` (i32) per-row parameters;
  ``elements[row, pair, E_*]`` Morison element constants, a 2-vector (the pair's even and odd
  element; kernels.hull.morison sums the pairs);
  ``y``, ``y_odd`` [row, point]: tether displacement y^n at even and at odd time levels n (a step
  reads one and writes the other), point N = platform; ``v[row, point]`` velocity v^{n-1/2};
  ``mid_velocities[row, point]`` a recording step's mid-step velocities (for the energy);
  ``platform_state[row, P_*]``: Y^n, V^{n-1/2}, V^{n-3/2};
  ``status[row]`` (i32): 0 running, 1 diverged, 2 tension beyond the time step's stability limit;
  ``node_current[row, point]`` current at each tether point, ``node_wave[row, point]`` the
  regular wave's velocity amplitude there, ``node_table`` a random sea's kinematics there
  (tether.loading);
  ``samples[row, sample - first_sample, O_*]`` outputs; ``snapshots[row, slot, point]`` tether shapes.
"""


# Models (row_int[:, I_MODEL])
CURVED, STRAIGHT, PRESCRIBED = 0, 1, 2
MODEL_CODES = {"curved": CURVED, "straight": STRAIGHT, "prescribed": PRESCRIBED}

# row_float columns
F_DT = 0  # time step (s)
F_HALF_LAPLACIAN = 1  # dt T / (2 m dz^2)
F_FOUR_B = 2  # 4 b with b = c dt / (2 m)
F_DZ = 3  # node spacing (m)
F_MASS = 4  # m = m0 + ma (kg/m)
F_DRAG = 5  # c (kg/m^2)
F_TENSION = 6  # T (N)
F_COUNT = 7  # n, number of tethers
F_LENGTH = 8  # L (m)
F_PLATFORM_MASS = 9  # M + A (kg)
F_TOP_MASS = 10  # n m dz / 2 (kg)
F_TOP_DRAG = 11  # n c dz / 2 (kg/m)
F_STRAIGHT_STIFFNESS = 12  # n T / L (N/m)
F_WAVE_NUMBER = 13  # k (rad/m), 0 for kinematics at the undisplaced position
F_WAVE_FREQUENCY = 14  # omega (rad/s)
F_WAVE_RAMP = 15  # wave fade-in duration (s)
F_INERTIA_COS = 16  # sum rho Cm V omega^2 a f sin(k x): inertia force = ramp (cos(phi) F_C + sin(phi) F_S)
F_INERTIA_SIN = 17  # sum rho Cm V omega^2 a f cos(k x)
# (with platform.diffraction "maccamy-fuchs" a column's rho Cm V is rho C_M V and its k x is k x + delta)
F_MOTION_MEAN = 18
F_MOTION_AMPLITUDE = 19
F_MOTION_FREQUENCY = 20
F_MOTION_RAMP = 21
F_DIVERGENCE_LIMIT = 22  # |Y| beyond this (m) counts as diverged
F_TOP_STIFFNESS = 23  # n T / dz (N/m): the tethers' pull on the platform is F_TOP_STIFFNESS (Y - y_{N-1})
F_WAVE_GRID_STEP = 24  # time step of the wave table (s), random seas
# Tether loads and set-down (used only by rows whose I_LOADING / I_TENSION_MODEL ask for them)
F_FLUID_INERTIA = 25  # (1 + Ca) rho pi D^2 / 4 (kg/m): wave inertia load per unit du/dt
F_INERTIA_STEP = 26  # dt / (2 m) F_FLUID_INERTIA: the wave inertia's share of a node's mid-step velocity per unit du/dt
F_TOP_FLUID_INERTIA = 27  # n dz / 2 F_FLUID_INERTIA (kg): the top half-cells' wave inertia load per unit du/dt
F_SETDOWN_STIFFNESS = 28  # rho g A_wp / n (N/m): tension rise per metre of set-down
F_TENSION_LIMIT = 29  # m dz^2 / dt^2 (N): the largest tension for which the time step is stable
F_LAPLACIAN_PER_TENSION = 30  # dt / (2 m dz^2): F_HALF_LAPLACIAN per newton of tension
F_STEADY_FORCE = 31  # a constant force on the platform (N), faded in with the wave: the wave drift (batch.steady_drift)
N_ROW_FLOAT = 32

# row_int columns
I_MODEL = 0
I_NODES = 1  # N segments; points 0..N, point N is the platform
I_ELEMENTS = 2
I_STEPS_PER_SAMPLE = 3
I_WAVE_TABLE = 4  # 1: the wave comes from the wave table (random sea), 0: analytic regular wave
I_LOADING = 5  # LOAD_NONE, LOAD_CURRENT or LOAD_WAVES (tether.loading)
I_TENSION_MODEL = 6  # TENSION_CONSTANT or TENSION_SETDOWN
I_FIRST_WAVE_NODE = 7  # first tether point with wave kinematics (points up to N); N + 1: none
I_SPLASH_SERIES = 8  # random seas with platform.splash_zone: the wave table's first splash-zone series (below); 0: none
N_ROW_INT = 9

LOAD_NONE, LOAD_CURRENT, LOAD_WAVES = 0, 1, 2
LOADING_CODES = {"none": LOAD_NONE, "current": LOAD_CURRENT, "current+waves": LOAD_WAVES}
TENSION_CONSTANT, TENSION_SETDOWN = 0, 1
TENSION_CODES = {"constant": TENSION_CONSTANT, "setdown": TENSION_SETDOWN}

# wave table series (random seas): wave[row, grid point - wave_origin[row], W_*], sampled every
# F_WAVE_GRID_STEP; each quantity is followed by its time derivative for cubic Hermite interpolation.
W_INERTIA = 0  # inertia force sum rho Cm V du/dt (N); MacCamy-Fuchs's per component on the columns
W_INERTIA_RATE = 1
W_FIRST_ELEMENT = 2  # element e: velocity at 2 + 2 e, acceleration at 3 + 2 e
# With platform.splash_zone, after the elements' series (padded to pairs), from I_SPLASH_SERIES:
# element e's s eta (kg/m, see E_SPLASH_COS) at I_SPLASH_SERIES + 2 e, its rate at + 1.
# Random seas with tether.loading "current+waves": the tether points' wave velocity and its rate
# on the same grid, node_table[row, grid point - wave_origin[row], K_*, j - I_FIRST_WAVE_NODE]:
# for one grid point the points lie side by side, so the tether sweep reads them with unit
# stride. The acceleration is the time derivative of the velocity's cubic Hermite interpolant.
K_VELOCITY, K_ACCELERATION = 0, 1
NODE_SERIES = 2

# elements columns
E_DRAG = 0  # rho Cd A / 2
E_CURRENT = 1  # U at the element (m/s)
E_WAVE_COS = 2  # omega a f(d) cos(k x): wave velocity = ramp (E_WAVE_COS cos(phi) - E_WAVE_SIN sin(phi))
E_WAVE_SIN = 3  # omega a f(d) sin(k x)
N_ELEMENT = 4
# Batches with platform.splash_zone: the drag constant follows the elevation eta at the element,
# E_DRAG + s eta with s per metre of elevation (kernels.hull.morison), for a regular wave
# E_DRAG + ramp (E_SPLASH_COS cos(phi) - E_SPLASH_SIN sin(phi)).
E_SPLASH_COS = 4  # s a cos(k x)
E_SPLASH_SIN = 5  # s a sin(k x)
N_SPLASH_ELEMENT = 6
# Element tables hold an even number of rows (a zero row after an odd count): see morison().

# platform_state columns
P_SURGE = 0
P_VELOCITY = 1  # V^{n-1/2}
P_PREVIOUS_VELOCITY = 2  # V^{n-3/2}
N_PLATFORM = 3

# samples columns
O_SURGE = 0
O_TOP_SLOPE = 1
O_HYDRODYNAMIC_FORCE = 2
O_ENERGY = 3
O_SURGE_VELOCITY = 4
O_TENSION = 5  # tension of each tether (N): constant, or with the set-down
N_OUTPUT = 6

# The tether pass (kernels.tether.tether_sweep) runs over whole vectors of this many points, so the
# point fields hold SWEEP_LANES - 1 ghost points above the top of the longest tether.
SWEEP_LANES = 4

# A row that has not diverged keeps |slope| below this: a tether slope of 1e3 is far past anything physical.
SLOPE_DIVERGENCE_LIMIT = 1.0e3
