/* The Sawyer on the 80 mm circle at -15 N, through asmc's C ABI, against
 * the plant of the Rust tests: joint velocities integrate exactly, a spring
 * surface (8.6 kN/m, 27 N.m/rad) lies 4 mm below the tool; the wrench is
 * given as a robot's estimate is, in the base frame about the tool tip.
 *
 *   circle URDF [TRACE]
 *
 * prints the force and tracking over the last 10 s; with TRACE, writes
 * every tick's inputs and outputs (one line each) for the Rust replay
 * (tests/c_programs.rs). Exit status: 0 done, 1 a failed call. */

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "asmc.h"

#define TICKS 1000
#define PI 3.14159265358979323846
#define N 7

static int check(AsmcStatus s, const char *what) {
  if (s != ASMC_STATUS_OK) {
    fprintf(stderr, "circle: %s: status %d: %s\n", what, (int)s, asmc_last_error());
    return 1;
  }
  return 0;
}

/* The surface's wrench on the tool at pose p ([x y z roll pitch yaw], with
 * R = Rx(roll) Ry(pitch) Rz(yaw)), in the base frame about the tool tip. */
static void surface(const double p[6], double height, double w[6]) {
  double depth = height - p[2];
  memset(w, 0, 6 * sizeof(double));
  if (depth <= 0.0) return;
  double zt[3] = {sin(p[4]), -sin(p[3]) * cos(p[4]), cos(p[3]) * cos(p[4])}; /* tool z in base */
  w[2] = 8600.0 * depth;
  /* a torque turning the tool axis back to the normal: (zt x -e_z) * k */
  w[3] = -zt[1] * 27.0;
  w[4] = zt[0] * 27.0;
}

int main(int argc, char **argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: circle URDF [TRACE]\n");
    return 2;
  }
  FILE *trace = argc > 2 ? fopen(argv[2], "w") : NULL;
  AsmcChain *chain = NULL;
  AsmcConfig *config = NULL;
  AsmcController *controller = NULL;
  AsmcDriver *driver = NULL;
  int failed = check(asmc_chain_from_urdf_file(argv[1], "right_arm_base_link", "tool_tip", &chain), "chain") ||
               check(asmc_config_new(ASMC_CONTROLLER_KIND_ASMC, "sawyer", N, &config), "config") ||
               check(asmc_controller_new(chain, config, &controller), "controller");
  double q[N], qd[N] = {0}, acc[N];
  size_t len = 0;
  for (int i = 0; i < N; i++) acc[i] = 8.0;
  AsmcDriverOptions options;
  failed = failed || check(asmc_config_get(config, "posture.q0", q, N, &len), "posture.q0") ||
           check(asmc_driver_options_default(&options), "options");
  options.max_acceleration = acc;
  options.dof = N;
  failed = failed || check(asmc_driver_new(controller, &options, &driver), "driver");
  double ts = 0.0;
  failed = failed || check(asmc_config_get(config, "ts", &ts, 1, &len), "ts");
  if (failed) return 1;

  double p0[6], p[6], ref[6], w[6];
  asmc_chain_pose(chain, q, N, p0);
  double height = p0[2] - 0.004;
  double sum = 0.0, sum2 = 0.0, track2 = 0.0, lateral = 0.0;
  int counted = 0, contact = 0;
  AsmcTick tick;
  for (int k = 0; k < TICKS; k++) {
    double t = k * ts, a = 2.0 * PI * t / 10.0;
    memcpy(ref, p0, sizeof ref);
    ref[0] += 0.08 * (cos(a) - 1.0);
    ref[1] += 0.08 * sin(a);
    if (check(asmc_chain_pose(chain, q, N, p), "pose")) return 1;
    surface(p, height, w);
    AsmcReading reading = {q, qd, N, 0.004, w, p, 0.0, ref};
    if (check(asmc_driver_tick(driver, &reading, &tick), "tick")) return 1;
    if (trace) {
      for (int i = 0; i < N; i++) fprintf(trace, "%.17g ", q[i]);
      for (int i = 0; i < N; i++) fprintf(trace, "%.17g ", qd[i]);
      for (int i = 0; i < 6; i++) fprintf(trace, "%.17g ", w[i]);
      for (int i = 0; i < 3; i++) fprintf(trace, "%.17g ", p[i]);
      for (int i = 0; i < 6; i++) fprintf(trace, "%.17g ", ref[i]);
      for (int i = 0; i < N; i++) fprintf(trace, "%.17g ", tick.command[i]);
      fprintf(trace, "%d %d\n", (int)tick.status, tick.ran ? (int)tick.phase : -1);
    }
    contact = tick.ran && tick.phase == ASMC_PHASE_CONTACT;
    if (t >= 10.0 && contact) {
      sum += tick.wrench[2];
      sum2 += (tick.wrench[2] + 15.0) * (tick.wrench[2] + 15.0);
      track2 += (p[0] - ref[0]) * (p[0] - ref[0]) + (p[1] - ref[1]) * (p[1] - ref[1]);
      lateral = fmax(lateral, fmax(fabs(tick.wrench[0]), fabs(tick.wrench[1])));
      counted++;
    }
    /* the plant: the joints follow the velocity command exactly */
    for (int i = 0; i < N; i++) {
      qd[i] = tick.command[i];
      q[i] += ts * qd[i];
    }
  }
  if (trace) fclose(trace);
  printf("circle (C): %d ticks, the last %d in contact: Fz mean %.2f N, error RMS %.2f N, tracking RMS %.2f mm, "
         "|Fx|,|Fy| <= %.2f N\n",
         TICKS, counted, counted ? sum / counted : NAN, counted ? sqrt(sum2 / counted) : NAN,
         counted ? 1e3 * sqrt(track2 / counted) : NAN, lateral);
  asmc_driver_free(driver);
  asmc_controller_free(controller);
  asmc_config_free(config);
  asmc_chain_free(chain);
  return counted > 0 ? 0 : 1;
}
