"""Index layout of the packed parameter vector and of the state vector.

The compiled kernels take one flat float64 parameter vector per entry (so a
batch is a 2-D array) and one flat float64 state vector. The names below are
the only place where the positions are spelled out.
"""

MAX_BODIES = 3
MAX_STATIONS = 16
MAX_SEGMENTS = MAX_STATIONS - 1

# --- parameter vector -----------------------------------------------------
P_NB = 0            # number of bodies
P_C = 1             # 3x3 coupling matrix C_ij = sum m a_i a_j (row major)
P_IDIAG = 10        # sum of mass inertias per body (3)
P_GM = 13           # g * sum(m a_i) per coordinate (3)
P_JK = 16           # joint stiffness (2)
P_JC = 18           # joint damping (2)
P_ROPE_K = 20
P_ROPE_C = 21
P_SHEAVE_A = 22     # sheave distance below the rope axis
P_SHEAVE_R = 23     # sheave radius
P_IT = 24           # trumpet inertia about L
P_KT = 25           # spring moment per rad: c * x_c^2
P_XD2 = 26          # damper lever squared: moment per rad/s = d * x_d^2
P_D = 27            # passive damper coefficient
P_DMIN = 28
P_DMAX = 29
P_RAIL = 30         # rail length
P_K = 31            # tyre stiffness
P_CC = 32           # tyre damping
P_E = 33            # restitution (rigid mode)
P_SPEED = 34
P_X0 = 35           # x_start
P_SHAPE = 36        # 0 polyline, 1 spline
P_NST = 37          # number of stations
P_LEN = 38          # trumpet length (last station)
P_TEND = 39         # time at which the sheave passes the rail end
P_ST = 40                                   # stations (MAX_STATIONS)
P_COEF = P_ST + MAX_STATIONS                # per side, per segment: a, b, c, d
P_COEF_SIDE = 4 * MAX_SEGMENTS
P_WMIN = P_COEF + 2 * P_COEF_SIDE           # per side: lowest wall value over [0, length]
# step control of the compliant integrator (step.py), derived in pack.py
P_H_FREE = P_WMIN + 2       # largest step with no contact
P_H_RAIL = P_H_FREE + 1     # largest step while the sheave touches the rail only
P_H_CONTACT = P_H_FREE + 2  # largest step while the sheave touches the trumpet
P_EVENT_TOL = P_H_FREE + 3  # width to which a non-smooth point is located [s]
P_SLOPE = P_H_FREE + 4      # largest wall slope |w'| of either side (gap-rate bound)
P_T_MOUTH = P_H_FREE + 5    # time at which the sheave crosses the mouth line
P_STEP_SCALE = P_H_FREE + 6 # factor on every step the rules allow (numerics.step_scale)
# carrier accelerations (chain.point_accelerations): each point's lever per
# coordinate, as the chain's a_i (docs/model.md, section 2)
P_CAR_A = P_H_FREE + 7      # the carrier's centre of mass (3)
P_PAS_A = P_CAR_A + 3       # the passenger point (3): along the bodies
P_PAS_E = P_PAS_A + 3       # the passenger point's offset across the last body (+y at rest)
# lateral rope compliance (the grip's displacement u on the rope); all 0 = the rigid rod
P_RLAT_ON = P_PAS_E + 1     # 1: the rope is compliant
P_RLAT_K = P_RLAT_ON + 1    # k = T (1/a + 1/b) held at the mouth's value [N/m] (0: k follows the grip)
P_RLAT_CC = P_RLAT_ON + 2   # damping per sqrt(k): c = CC sqrt(k), CC = 2 zeta sqrt(m_grip)
P_RLAT_T = P_RLAT_ON + 3    # tension T where k follows the grip (else 0)
P_RLAT_XA = P_RLAT_ON + 4   # x of the support behind the grip (the last tower)
P_RLAT_XB = P_RLAT_ON + 5   # x of the support ahead of it (the station's first rope sheave)
P_MTOT = P_RLAT_ON + 6      # the vehicle's total mass (the u-u entry of the mass matrix)
P_B = P_RLAT_ON + 7         # sum(m a_i) per coordinate (3): the u-phi_i coupling, times cos(phi_i)
# 1: a trumpet-touched step integrates the damper's term on the trumpet's rate
# exactly (exponential RK4) and is not limited by the damper's rate; set by a
# controller's model only (agents.mpc etd=1), never by a scenario: 0 in pack.py
P_ETD = P_B + 3
P_SIZE = P_ETD + 1

SHAPE_POLYLINE = 0
SHAPE_SPLINE = 1

# --- state vector -----------------------------------------------------------
# Positions and rates of the vehicle (padded to 3 bodies), trumpet, and the
# cumulative works of docs/model.md, section 3, each integrated from its own power.
S_PHI = 0           # phi_1..3
S_DPHI = 3          # dphi_1..3
S_PHIT = 6
S_DPHIT = 7
S_WJ = 8            # W_joints
S_WC = 9            # W_contact
S_WR = 10           # W_rope
S_WD = 11           # W_damper
S_IMPT = 12         # integral of the trumpet's F_N dt (impulse)
S_IMPR = 13         # integral of the rail's F_N dt
S_CORE = 14         # the slots above: what the rigid mode (reference.py) integrates
S_U = 14            # the grip's lateral displacement on the rope (0 for the rigid rod)
S_DU = 15
S_SIZE = 16

# --- contact sample (per side: 0 left, 1 right) -----------------------------
C_FN = 0            # total normal force
C_FX = 1
C_FY = 2
C_FL = 3            # left side
C_FR = 4            # right side
C_FRAIL = 5         # part carried by the fixed rail
C_GAPL = 6
C_GAPR = 7
C_ECON = 8          # tyre spring energy
C_QPHI1 = 9         # generalized contact force on phi_1
C_QT = 10           # generalized contact force on phi_T
C_PLOSS = 11        # contact loss power
C_SIG = 12          # contact signature: which feature of which side touches, clipped or not
C_TRUMPET = 13      # 1 while a side touches the trumpet (the trumpet is coupled to the vehicle)
C_GDOTL = 14        # gap rate of a touching side (0 where it does not touch)
C_GDOTR = 15
C_SIZE = 16

# --- running statistics of a run or an episode -----------------------------
R_PEAK = 0          # peak F_N over every step (trumpet and rail)
R_PEAK_TRUMPET = 1
R_PEAK_RAIL = 2
R_T_PEAK = 3
R_CONTACT_TIME = 4  # time with F_N > 0 on the trumpet
R_IMPULSE = 5       # integral of the trumpet's F_N dt
R_N_CONTACTS = 6    # separate trumpet contact phases
R_MAX_PHIT = 7      # largest |phi_T|
R_T_MAX_PHIT = 8
R_IN_CONTACT = 9    # 1 while the trumpet touches (for counting phases)
R_PHIT_AT_MAX = 10  # signed phi_T at its largest |phi_T|
R_RAIL_TIME = 11
R_RAIL_IMPULSE = 12
R_STEPS = 13        # integration steps taken (diagnostic of the integrator's cost)
R_EVENTS = 14       # non-smooth points located
R_MAX_AY = 15       # largest |a_y| at the carrier's centre of mass [m/s^2]
R_MAX_AZ = 16       # largest |a_z| there
R_MAX_AY_P = 17     # the same at the passenger point
R_MAX_AZ_P = 18
R_MAX_A_P = 19      # largest |a| at the passenger point (the comfort term's measure)
R_SIZE = 20

# --- status codes of the kernels ---------------------------------------------
OK = 0
MOUTH_OUTSIDE = 1   # the sheave reached the mouth behind a lip
NONFINITE = 2       # the state blew up
