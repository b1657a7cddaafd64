// The navforge_sim module's inputs, at its C++ core: settings, newEpisode's scans, viewpoints,
// headings and elevations (any double: NaN and infinities included) and makeAction's indices
// and angles, in an order the input chooses, on the small world of tests/fuzz/world. Errors
// are the exceptions MatterSim raises (Python sees them as ValueError, IndexError, ...).
#include <stdexcept>

#include "fuzz_util.h"
#include "navforge/sim/simulator.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace navforge;
  fuzz::Bytes in(data, size);
  static const char* viewpoints[] = {"a", "b", "c", "zz", ""};
  try {
    Simulator sim;
    SimSettings& s = sim.settings();
    s.nav_graph_path = NAVFORGE_FUZZ_WORLD;
    s.rendering = false;
    s.batch_size = 1 + in.byte() % 3;
    s.discretized = in.byte() & 1;
    s.restricted = in.byte() & 1;
    if (in.byte() & 1) sim.set_elevation_limits(in.f64(), in.f64());
    sim.initialize();
    for (int op = 0; op < 16 && !in.empty(); ++op) {
      const size_t n = in.byte() % 4;  // a wrong batch size is an error too
      if (in.byte() % 3 == 0) {
        std::vector<std::string> scans(n, in.byte() & 7 ? "line" : in.str(8)), vps;
        std::vector<double> h, e;
        for (size_t i = 0; i < n; ++i) {
          vps.push_back(in.byte() & 7 ? viewpoints[in.byte() % 5] : in.str(8));
          h.push_back(in.byte() & 3 ? double(in.byte()) / 20 : in.f64());
          e.push_back(in.byte() & 3 ? double(int(in.byte()) - 128) / 100 : in.f64());
        }
        sim.new_episode(scans, vps, h, e);
      } else {
        std::vector<int64_t> ix;
        std::vector<double> h, e;
        for (size_t i = 0; i < n; ++i) {
          ix.push_back(in.byte() & 3 ? int64_t(in.byte() % 4) : int64_t(int32_t(in.u32())));
          h.push_back(in.byte() & 3 ? double(int(in.byte()) - 128) / 50 : in.f64());
          e.push_back(in.byte() & 3 ? double(int(in.byte()) - 128) / 50 : in.f64());
        }
        sim.make_action(ix, h, e);
      }
      for (const SimState& st : sim.states()) (void)st.navigableLocations.size();
    }
  } catch (const std::invalid_argument&) {
  } catch (const std::out_of_range&) {
  } catch (const std::domain_error&) {
  } catch (const std::runtime_error&) {
  }
  return 0;
}
