/* Each bad argument gets its code, and a message naming it: null handles,
 * a wrong joint count, an unknown key, a NaN. Built with
 * -fsanitize=address,undefined by tests/c_programs.rs and run clean.
 *
 *   errors URDF
 *
 * Exit status: 0 every code as documented, 1 not (the line says which). */

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "asmc.h"

static int failures = 0;

static void expect(AsmcStatus got, AsmcStatus want, const char *in_message, const char *what) {
  const char *message = asmc_last_error();
  if (got != want || (in_message && !strstr(message, in_message))) {
    fprintf(stderr, "FAIL %s: status %d (want %d), message \"%s\" (want it to name \"%s\")\n", what, (int)got,
            (int)want, message, in_message ? in_message : "");
    failures++;
  } else {
    printf("ok   %-40s %d: %s\n", what, (int)got, got == ASMC_STATUS_OK ? "" : message);
  }
}

int main(int argc, char **argv) {
  if (argc < 2) return 2;
  AsmcChain *chain = NULL;
  AsmcConfig *config = NULL, *six = NULL;
  AsmcController *controller = NULL;
  AsmcDriver *driver = NULL;
  double values[8] = {0};
  size_t len = 0;

  expect(asmc_chain_from_urdf_file(NULL, "a", "b", &chain), ASMC_STATUS_NULL_ARGUMENT, "path", "null path");
  expect(asmc_chain_from_urdf_file(argv[1], "right_arm_base_link", "tool_tip", NULL), ASMC_STATUS_NULL_ARGUMENT,
         "out_chain", "null out pointer");
  expect(asmc_chain_from_urdf_file("/no/such.urdf", "a", "b", &chain), ASMC_STATUS_URDF, NULL, "a missing file");
  expect(asmc_chain_from_urdf_file(argv[1], "right_arm_base_link", "no_such_link", &chain), ASMC_STATUS_URDF,
         "no_such_link", "a missing link");
  expect(asmc_chain_from_urdf_file(argv[1], "right_arm_base_link", "right_l4", &chain), ASMC_STATUS_UNSUPPORTED,
         "5 joints", "a 5-joint path");
  expect(asmc_chain_from_urdf_file(argv[1], "right_arm_base_link", "tool_tip", &chain), ASMC_STATUS_OK, NULL,
         "the Sawyer");
  expect(asmc_config_new(ASMC_CONTROLLER_KIND_ASMC, "fast", 7, &config), ASMC_STATUS_BAD_VALUE, "preset",
         "an unknown preset");
  expect(asmc_config_new(ASMC_CONTROLLER_KIND_ASMC, "sawyer", 5, &config), ASMC_STATUS_UNSUPPORTED, "dof",
         "5 joints");
  expect(asmc_config_new(ASMC_CONTROLLER_KIND_ASMC, "sawyer", 7, &config), ASMC_STATUS_OK, NULL, "a config");
  expect(asmc_config_set(config, "targets.fz_reff", values, 1), ASMC_STATUS_UNKNOWN_KEY, "targets.fz_reff",
         "an unknown key");
  values[0] = NAN;
  expect(asmc_config_set(config, "targets.fz_ref", values, 1), ASMC_STATUS_NOT_FINITE, "targets.fz_ref",
         "a NaN value");
  values[0] = 1.0;
  expect(asmc_config_set(config, "posture.q0", values, 3), ASMC_STATUS_WRONG_SIZE, "posture.q0",
         "3 values for 7");
  values[0] = -1.0;
  expect(asmc_config_set(config, "ts", values, 1), ASMC_STATUS_BAD_VALUE, "ts", "a negative period");
  values[0] = -12.0;
  expect(asmc_config_set(config, "targets.fz_ref", values, 1), ASMC_STATUS_OK, NULL, "Fz,ref = -12 N");
  expect(asmc_config_get(config, "targets.fz_ref", values, 1, &len), ASMC_STATUS_OK, NULL, "read back");
  if (values[0] != -12.0 || len != 1) {
    fprintf(stderr, "FAIL read back: %g (%zu)\n", values[0], len);
    failures++;
  }
  expect(asmc_config_get(config, "posture.q0", values, 2, &len), ASMC_STATUS_WRONG_SIZE, "room for 2",
         "too little room");
  char text[32];
  expect(asmc_config_get_text(config, "tracking.normal_rows", text, sizeof text, &len), ASMC_STATUS_OK, NULL,
         "a text key");
  expect(asmc_config_set_text(config, "tracking.normal_rows", "sideways"), ASMC_STATUS_BAD_VALUE,
         "tracking.normal_rows", "an unknown choice");
  expect(asmc_config_new(ASMC_CONTROLLER_KIND_ASMC, "sawyer", 6, &six), ASMC_STATUS_OK, NULL, "a 6-joint config");
  expect(asmc_controller_new(chain, six, &controller), ASMC_STATUS_WRONG_SIZE, "6 joints", "6 joints on 7");
  expect(asmc_controller_new(NULL, config, &controller), ASMC_STATUS_NULL_ARGUMENT, "chain", "a null chain");
  expect(asmc_controller_new(chain, config, &controller), ASMC_STATUS_OK, NULL, "a controller");

  AsmcDriverOptions options;
  asmc_driver_options_default(&options);
  double acc[7] = {8, 8, 8, 8, 8, 8, 8};
  expect(asmc_driver_new(controller, &options, &driver), ASMC_STATUS_WRONG_SIZE, "max_acceleration",
         "no acceleration limits");
  options.max_acceleration = acc;
  options.dof = 7;
  expect(asmc_driver_new(controller, &options, &driver), ASMC_STATUS_OK, NULL, "a driver");

  double q[7], qd[7] = {0}, w[6] = {0, 0, -1, 0, 0, 0}, ref[6];
  asmc_config_get(config, "posture.q0", q, 7, &len);
  asmc_chain_pose(chain, q, 7, ref);
  AsmcTick tick;
  AsmcReading reading = {q, qd, 7, 0.0, w, NULL, 0.0, ref};
  expect(asmc_driver_tick(NULL, &reading, &tick), ASMC_STATUS_NULL_ARGUMENT, "driver", "a null driver");
  expect(asmc_driver_tick(driver, NULL, &tick), ASMC_STATUS_NULL_ARGUMENT, "reading", "a null reading");
  expect(asmc_driver_tick(driver, &reading, NULL), ASMC_STATUS_NULL_ARGUMENT, "tick", "a null tick");
  reading.dof = 6;
  expect(asmc_driver_tick(driver, &reading, &tick), ASMC_STATUS_WRONG_SIZE, "reading.q", "6 joints read");
  reading.dof = 7;
  reading.qd = NULL;
  expect(asmc_driver_tick(driver, &reading, &tick), ASMC_STATUS_NULL_ARGUMENT, "reading.qd", "null joint rates");
  reading.qd = qd;
  expect(asmc_driver_tick(driver, &reading, &tick), ASMC_STATUS_OK, NULL, "a tick");
  double moving[7] = {0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5}; /* a command to ramp down from */
  expect(asmc_driver_hold(driver, moving, 7), ASMC_STATUS_OK, NULL, "hold 0.5 rad/s");
  expect(asmc_driver_hold(driver, moving, 6), ASMC_STATUS_WRONG_SIZE, "qd", "hold 6 joints");
  w[2] = NAN;
  expect(asmc_driver_tick(driver, &reading, &tick), ASMC_STATUS_NOT_FINITE, "reading.wrench", "a NaN wrench");
  int finite = 1;
  for (int i = 0; i < 7; i++) finite = finite && isfinite(tick.command[i]);
  if (!finite || tick.status != ASMC_DRIVER_STATUS_STOPPING) {
    fprintf(stderr, "FAIL a NaN wrench: the command is not finite or the driver is not stopping (%d)\n",
            (int)tick.status);
    failures++;
  }
  char reason[256];
  expect(asmc_driver_stop_reason(driver, reason, sizeof reason, &len), ASMC_STATUS_OK, NULL, "the stop's reason");
  printf("     reason: %s\n", reason);
  expect(asmc_driver_restart(driver), ASMC_STATUS_REFUSED, "restart", "a restart while ramping");

  asmc_driver_free(driver);
  asmc_controller_free(controller);
  asmc_config_free(six);
  asmc_config_free(config);
  asmc_chain_free(chain);
  asmc_driver_free(NULL); /* null: nothing */
  printf("%s\n", failures ? "FAILED" : "every code as documented");
  return failures ? 1 : 0;
}
