// The circle of c/circle.c through the C++ wrapper (include/asmc.hpp):
// the Sawyer at -15 N on the spring surface of the Rust tests' plant.
//
//   circle_cpp URDF
#include <cmath>
#include <cstdio>

#include "asmc.hpp"

int main(int argc, char **argv) {
  if (argc < 2) return 2;
  try {
    asmc::Chain chain(argv[1], "right_arm_base_link", "tool_tip");
    asmc::Config config(ASMC_CONTROLLER_KIND_ASMC, "sawyer", chain.dof());
    asmc::Controller controller(chain, config);
    asmc::Driver driver(controller, asmc::limits(chain.dof(), 8.0));
    std::vector<double> q = config.get("posture.q0"), qd(q.size(), 0.0);
    const double ts = config.get("ts")[0];
    const auto p0 = chain.pose(q.data(), q.size());
    const double height = p0[2] - 0.004;
    double err2 = 0.0;
    int counted = 0;
    for (int k = 0; k < 1000; k++) {
      const double t = k * ts, a = 2.0 * 3.14159265358979323846 * t / 10.0;
      auto ref = p0;
      ref[0] += 0.08 * (std::cos(a) - 1.0);
      ref[1] += 0.08 * std::sin(a);
      const auto p = chain.pose(q.data(), q.size());
      std::array<double, 6> w{};
      const double depth = height - p[2];
      if (depth > 0.0) {
        w[2] = 8600.0 * depth;
        w[3] = std::sin(p[3]) * std::cos(p[4]) * 27.0;
        w[4] = std::sin(p[4]) * 27.0;
      }
      const AsmcReading reading{q.data(), qd.data(), q.size(), 0.004, w.data(), p.data(), 0.0, ref.data()};
      const AsmcTick tick = driver.tick(reading);
      if (t >= 10.0 && tick.ran && tick.phase == ASMC_PHASE_CONTACT) {
        err2 += (tick.wrench[2] + 15.0) * (tick.wrench[2] + 15.0);
        counted++;
      }
      for (std::size_t i = 0; i < q.size(); i++) {
        qd[i] = tick.command[i];
        q[i] += ts * qd[i];
      }
    }
    std::printf("circle (C++): Fz error RMS %.2f N over the last %d ticks in contact\n",
                counted ? std::sqrt(err2 / counted) : NAN, counted);
    return counted > 0 ? 0 : 1;
  } catch (const asmc::Error &e) {
    std::fprintf(stderr, "circle_cpp: %s (status %d)\n", e.what(), static_cast<int>(e.status()));
    return 1;
  }
}
