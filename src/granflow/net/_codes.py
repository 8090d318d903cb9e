"""The integer codes the compiled kernels return and read.

Status codes (each turned into one of granflow's exceptions by
:func:`granflow.net.unitprocess.error_for`), the reasons a march stops, the kinds of boundary
segment the march reads (:class:`granflow.net.boundaries._Encoding`) and the columns of the
line-node table.  Plain module constants: numba compiles them into the kernels as literals.
"""

# --- status codes (translated into exceptions by the Python layer) -----------------------------
OK = 0
INTERIOR_NO_CONVERGENCE = 1
INTERIOR_NOT_FINITE = 2
CROSSING_ALPHA = 3
CROSSING_BETA = 4
BOUNDARY_ALONG = 5
BOUNDARY_LEAVES = 6
BOUNDARY_NO_CONVERGENCE = 7
BOUNDARY_NOT_FINITE = 8
LINE_NO_INTERSECTION = 9
LINE_DEGENERATE_JACOBIAN = 10
LINE_SINGULAR_JACOBIAN = 11
LINE_SEARCH_FAILED = 12
LINE_NO_CONVERGENCE = 13
LINE_TURNS_BACK = 14
LINE_FROM_DOWNSTREAM = 15
LINE_NEGATIVE_PRESSURE = 16
LINE_TYPE = 17
OUTSIDE_NET = 18
GRADIENT_SINGULAR = 19
VELOCITY_NOT_FINITE = 20
NO_VELOCITY_CONDITION = 21

# --- stop reasons of a march ------------------------------------------------------------------
STOP_MAX_GENERATIONS = 0
STOP_EXHAUSTED = 1
STOP_OUTLET = 2

# --- boundary segment kinds -------------------------------------------------------------------
SEG_NONE = 0
SEG_LINE = 1
SEG_PRESCRIBED = 2
SEG_DISCONTINUITY = 3
SEG_CHARACTERISTIC = 4
SEG_POLYLINE = 5

#: Columns of the line-node table written by the march.
LINE_COLUMNS = ("x", "y", "p_minus", "psi_minus", "eta", "p_plus", "psi_plus", "chord_x", "chord_y",
                "type_margin", "lam", "mu")
_NLC = len(LINE_COLUMNS)

_BIG = 1e300
