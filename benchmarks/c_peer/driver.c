/* SUNDIALS CVODE on the C model: BDF with a dense direct solver (CVODE's own difference-
   quotient Jacobian), the engine benchmark's tolerances, and the piston's event found by
   CVODE's root finding. One call integrates one smooth segment of the hybrid run (the Python
   driver, scipy_engine.hybrid, applies the events between segments, as for every peer). */

#include <stdlib.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "params.h"

/* the event ending a segment: the free piston reaching the impact plane, the end of the hold
   after an impact, the resting piston lifting off */
enum { EVENT_IMPACT = 0, EVENT_RELEASE = 1, EVENT_LIFT = 2 };

typedef struct {
    Params params;
    int free, event;
    double release;
    SUNContext ctx;
    N_Vector y, atol;
    SUNMatrix A;
    SUNLinearSolver ls;
    void *mem;
    int started;
} Peer;

typedef struct {
    double t_event, x_max;
    long steps, rhs_evaluations, jacobians, setups, error_test_failures, newton_iterations, newton_failures;
    int status; /* 0: reached t_end, 1: event, negative: CVODE's error flag */
} Segment;

static int f(sunrealtype t, N_Vector s, N_Vector ds, void *data) {
    (void)t;
    Peer *peer = data;
    peer_rhs(&peer->params, N_VGetArrayPointer(s), peer->free, N_VGetArrayPointer(ds));
    return 0;
}

/* the event functions of scipy_engine.hybrid, in the same units */
static int g(sunrealtype t, N_Vector s, sunrealtype *out, void *data) {
    Peer *peer = data;
    const double *sv = N_VGetArrayPointer(s);
    if (peer->event == EVENT_IMPACT) {
        out[0] = (sv[X] * 1e-3 + 1e-9) * 1e3;
    } else if (peer->event == EVENT_RELEASE) {
        out[0] = (peer->release - t) * 1e3;
    } else {
        double y[N_STATES];
        peer_to_si(sv, y, peer->params.P_ATM);
        out[0] = (peer_lift_force(&peer->params, y) - peer->params.LIFT_THRESHOLD_N) * 1e-3;
    }
    return 0;
}

Peer *peer_new(const Params *params, double rtol, const double *atol) {
    Peer *peer = calloc(1, sizeof(Peer));
    peer->params = *params;
    if (SUNContext_Create(NULL, &peer->ctx)) return NULL;
    peer->y = N_VNew_Serial(N_STATES, peer->ctx);
    peer->atol = N_VNew_Serial(N_STATES, peer->ctx);
    for (int k = 0; k < N_STATES; k++) NV_Ith_S(peer->atol, k) = atol[k];
    peer->A = SUNDenseMatrix(N_STATES, N_STATES, peer->ctx);
    peer->ls = SUNLinSol_Dense(peer->y, peer->A, peer->ctx);
    peer->mem = CVodeCreate(CV_BDF, peer->ctx);
    CVodeInit(peer->mem, f, 0.0, peer->y);
    CVodeSVtolerances(peer->mem, rtol, peer->atol);
    CVodeSetUserData(peer->mem, peer);
    CVodeSetLinearSolver(peer->mem, peer->ls, peer->A);
    CVodeSetMaxNumSteps(peer->mem, 100000000L);
    CVodeRootInit(peer->mem, 1, g);
    return peer;
}

/* integrates from (t0, s0) (solver coordinates) to the segment's event or t_end; the state
   there in s0 */
void peer_segment(Peer *peer, int free, int event, double release, double t0, double *s0, double t_end, Segment *out) {
    peer->free = free;
    peer->event = event;
    peer->release = release;
    for (int k = 0; k < N_STATES; k++) NV_Ith_S(peer->y, k) = s0[k];
    CVodeReInit(peer->mem, t0, peer->y);
    int direction = event == EVENT_LIFT ? 1 : -1;
    CVodeSetRootDirection(peer->mem, &direction);
    CVodeSetStopTime(peer->mem, t_end);
    double t = t0, x_max = s0[X] * 1e-3;
    int flag = CV_SUCCESS;
    while (t < t_end) {
        flag = CVode(peer->mem, t_end, peer->y, &t, CV_ONE_STEP);
        if (flag < 0) break;
        double x = NV_Ith_S(peer->y, X) * 1e-3;
        if (x > x_max) x_max = x;
        if (flag == CV_ROOT_RETURN || flag == CV_TSTOP_RETURN) break;
    }
    long steps, nfe, nfels, nje; /* since the CVodeReInit above, which zeroes them */
    CVodeGetNumSteps(peer->mem, &steps);
    CVodeGetNumRhsEvals(peer->mem, &nfe);
    CVodeGetNumLinRhsEvals(peer->mem, &nfels);
    CVodeGetNumJacEvals(peer->mem, &nje);
    for (int k = 0; k < N_STATES; k++) s0[k] = NV_Ith_S(peer->y, k);
    out->t_event = t;
    out->x_max = x_max;
    out->steps = steps;
    out->rhs_evaluations = nfe + nfels;
    out->jacobians = nje;
    CVodeGetNumLinSolvSetups(peer->mem, &out->setups);
    CVodeGetNumErrTestFails(peer->mem, &out->error_test_failures);
    CVodeGetNumNonlinSolvIters(peer->mem, &out->newton_iterations);
    CVodeGetNumNonlinSolvConvFails(peer->mem, &out->newton_failures);
    out->status = flag < 0 ? flag : (flag == CV_ROOT_RETURN ? 1 : 0);
}

void peer_free(Peer *peer) {
    CVodeFree(&peer->mem);
    SUNLinSolFree(peer->ls);
    SUNMatDestroy(peer->A);
    N_VDestroy(peer->y);
    N_VDestroy(peer->atol);
    SUNContext_Free(&peer->ctx);
    free(peer);
}

/* the parameter names, in the order of the Params struct, for the Python side */
static const char *NAMES[] = {
#define NAME(name) #name,
    PEER_PARAMETERS(NAME) PEER_CONSTANTS(NAME)
#undef NAME
    NULL};

const char **peer_names(void) { return NAMES; }

/* the named choices the C model implements, "name=option" (the NumPy model's readings) */
static const char *READINGS[] = {"valve_topology=differential", "valve_topology=double_pilot",
                                 "passage_model=inertial", "passage_model=none", "passage_model=resistive",
                                 "passage_flow_law=constant", "passage_flow_law=churchill", "passage_flow_law=laminar",
                                 "piston_clamping_law=static", "piston_clamping_law=sliding",
                                 "fit_shear_law=eccentric", "fit_shear_law=concentric",
                                 "return_line_law=turbulent", "return_line_law=laminar", "contact_model=restitution", NULL};

const char **peer_readings(void) { return READINGS; }
