// navforge_sim: the Matterport3D Simulator's Python API over navforge (docs/simulator.md), so
// `import navforge_sim as MatterSim` runs EnvDrop, Speaker-Follower, PREVALENT, HAMT or DUET
// code unchanged, with no OpenGL. Both call styles are served: the batched one (lists in,
// getState() a list) and the single-episode one of EnvDrop-era code (init(), scalars in,
// getState() one state).
#include <atomic>
#include <mutex>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "navforge/sim/simulator.h"

// tests/fuzz/fuzz_python.cpp compiles this file into a fuzzer that embeds the interpreter: there
// the module is registered with that interpreter instead of being loaded from a shared object.
#ifdef NAVFORGE_SIM_EMBEDDED
#include <pybind11/embed.h>
#define NAVFORGE_SIM_MODULE PYBIND11_EMBEDDED_MODULE
#else
#define NAVFORGE_SIM_MODULE PYBIND11_MODULE
#endif

namespace py = pybind11;
using navforge::SimState;
using navforge::SimViewpoint;

namespace {

// Threads (docs/simulator.md, "Threads"). Python threads may call one Simulator or many at once.
// Every call on a simulator runs under that simulator's mutex, so the calls on one simulator are
// serialised (as MatterSim's, which keep the GIL). A simulator whose calls are long (rendering on,
// or a batch of kLongBatch or more) releases the GIL before it takes the mutex, so that simulators
// in different threads run in parallel. One whose calls are short keeps the GIL, as MatterSim
// does: handing the GIL over costs more than such a call's work (measured: two threads walking
// two simulators without rendering went 0.29x the speed of one when every call released it, and
// 0.96x with the GIL kept: benchmarks/bench_sim.py --threads).
// The work under the mutex never touches Python, so a thread holding the mutex never waits for
// the GIL, and a thread waiting for the mutex with the GIL held waits for one that needs nothing
// of it. getState() copies the states under the mutex and builds the Python objects after.

// MatterSim's Simulator: the core plus the Python-side details (call style, images as arrays).
class PySimulator {
 public:
  static constexpr unsigned kLongBatch = 8;

 private:
  template <class F> auto under_mutex(F& f) {
    std::lock_guard<std::mutex> lock(mutex_);
    // After the call, whatever it did (initialize, close, a setter, an exception): are the next
    // calls long? Rendering and the batch size are fixed once the simulator is initialized.
    struct Update {
      PySimulator* p;
      ~Update() {
        const navforge::SimSettings& s = p->sim_.settings();
        p->long_calls_ = p->sim_.initialized() && (s.rendering || s.batch_size >= kLongBatch);
      }
    } update{this};
    return f(sim_);
  }
 public:
  // f(sim) with this simulator's mutex held, and the GIL released if the calls are long; f must
  // not touch Python.
  template <class F> auto locked(F&& f) {
    if (!long_calls_.load()) return under_mutex(f);
    py::gil_scoped_release release;
    return under_mutex(f);
  }
  // Configuration that MatterSim ignores once the simulator is initialized.
  template <class F> void before_init(F&& f) {
    locked([&](navforge::Simulator& sim) {
      if (!sim.initialized()) f(sim.settings());
    });
  }
  void new_episode(const std::vector<std::string>& scan, const std::vector<std::string>& vp,
                   const std::vector<double>& heading, const std::vector<double>& elevation, bool single) {
    locked([&](navforge::Simulator& sim) {
      sim.new_episode(scan, vp, heading, elevation);
      single_ = single;
    });
  }
  void initialize(bool single) {
    locked([&](navforge::Simulator& sim) {
      if (single) single_ = true;
      sim.initialize();
    });
  }

  // What getState() returns, copied under the mutex: the states, each one's store features, the
  // call style and the camera size (for the blank image).
  struct Snapshot {
    std::vector<SimState> states;
    std::vector<std::vector<float>> features;
    int views = 0, dim = 0, width = 0, height = 0;
    bool single = false;
  };
  Snapshot snapshot() {
    return locked([&](navforge::Simulator& sim) {
      if (!sim.initialized()) throw std::runtime_error("MatterSim: newEpisode must be called before getState");
      Snapshot out;
      out.states = sim.states();
      if (const navforge::FeatureStore* store = sim.feature_store()) {
        out.views = store->info().views;
        out.dim = store->info().dim;
        for (size_t i = 0; i < out.states.size(); ++i) out.features.push_back(sim.features(i));
      }
      out.width = sim.settings().width;
      out.height = sim.settings().height;
      out.single = single_;
      return out;
    });
  }
  // Rendering off: one unused H×W×3 buffer shared by every state, as MatterSim's. Read and
  // written with the GIL held only.
  py::object blank(int width, int height) {
    if (!blank_ || blank_width_ != width || blank_height_ != height) {
      py::array_t<uint8_t> zeros({height, width, 3});
      std::memset(zeros.mutable_data(), 0, zeros.nbytes());
      blank_ = zeros;
      blank_width_ = width;
      blank_height_ = height;
    }
    return blank_;
  }

 private:
  std::mutex mutex_;
  std::atomic<bool> long_calls_{false};  // written under mutex_, read before taking it
  navforge::Simulator sim_;  // under mutex_
  bool single_ = false;      // under mutex_: the last newEpisode was the single-episode (scalar) form
  py::object blank_;         // under the GIL
  int blank_width_ = 0, blank_height_ = 0;
};

// The observation of one environment, as MatterSim's SimState reads in Python; `features` is
// navforge's addition (the store's [36, D] at the location, when a store is set).
struct PyState {
  SimState s;
  py::object rgb, features;
};

py::array_t<uint8_t> image_array(const cv::Mat& m) {
  py::array_t<uint8_t> a({m.rows, m.cols, 3});
  for (int r = 0; r < m.rows; ++r) std::memcpy(a.mutable_data(r, 0, 0), m.ptr<uint8_t>(r), size_t(m.cols) * 3);
  return a;
}

PyState make_state(PySimulator& p, PySimulator::Snapshot& snap, size_t i) {
  PyState out{std::move(snap.states[i]), py::none(), py::none()};
  if (out.s.rgb.empty()) {
    out.rgb = p.blank(snap.width, snap.height);
  } else {
    out.rgb = image_array(out.s.rgb);
    out.s.rgb.release();
  }
  if (!snap.features.empty()) {
    const std::vector<float>& f = snap.features[i];
    py::array_t<float> a({snap.views, snap.dim});
    std::memcpy(a.mutable_data(), f.data(), f.size() * 4);
    out.features = a;
  }
  return out;
}

}  // namespace

NAVFORGE_SIM_MODULE(navforge_sim, m) {
  m.doc() = "The Matterport3D Simulator's Python API over navforge's graphs, skyboxes and feature stores (no OpenGL).";
  // pybind11 looks numpy's C API up once, in a function-local static, on the first array made.
  // Made first from two threads, one waits for that static holding the GIL while the other needs
  // the GIL to finish the lookup: a deadlock. So the lookup happens here, at import, on one thread.
  (void)py::array_t<uint8_t>(0);
  (void)py::array_t<float>(0);
  py::class_<SimViewpoint>(m, "ViewPoint")
      .def_readonly("viewpointId", &SimViewpoint::viewpointId)
      .def_readonly("ix", &SimViewpoint::ix)
      .def_readonly("x", &SimViewpoint::x)
      .def_readonly("y", &SimViewpoint::y)
      .def_readonly("z", &SimViewpoint::z)
      .def_readonly("rel_heading", &SimViewpoint::rel_heading)
      .def_readonly("rel_elevation", &SimViewpoint::rel_elevation)
      .def_readonly("rel_distance", &SimViewpoint::rel_distance)
      .def_property_readonly("point", [](const SimViewpoint& v) { return std::vector<double>{v.x, v.y, v.z}; })
      .def("__repr__", [](const SimViewpoint& v) { return "<ViewPoint " + v.viewpointId + ">"; });
  py::class_<PyState>(m, "SimState")
      .def_property_readonly("scanId", [](const PyState& s) { return s.s.scanId; })
      .def_property_readonly("step", [](const PyState& s) { return s.s.step; })
      .def_readonly("rgb", &PyState::rgb)
      .def_property_readonly("depth", [](const PyState&) -> py::object {
        throw std::invalid_argument("navforge_sim: depth images are not supported (skyboxes hold no depth)");
      })
      .def_property_readonly("location", [](const PyState& s) { return s.s.location; })
      .def_property_readonly("heading", [](const PyState& s) { return s.s.heading; })
      .def_property_readonly("elevation", [](const PyState& s) { return s.s.elevation; })
      .def_property_readonly("viewIndex", [](const PyState& s) { return s.s.viewIndex; })
      .def_property_readonly("navigableLocations", [](const PyState& s) { return s.s.navigableLocations; })
      .def_readonly("features", &PyState::features);

  using P = PySimulator;
  py::class_<P>(m, "Simulator")
      .def(py::init<>())
      .def("setDatasetPath", [](P& p, const std::string& v) { p.before_init([&](auto& s) { s.dataset_path = v; }); })
      .def("setNavGraphPath", [](P& p, const std::string& v) { p.before_init([&](auto& s) { s.nav_graph_path = v; }); })
      .def("setFeaturesPath", [](P& p, const std::string& v) { p.before_init([&](auto& s) { s.feature_store = v; }); },
           "navforge: a feature store whose [36, D] features each state carries as `features`")
      .def("setCameraResolution", [](P& p, int w, int h) {
        p.locked([&](navforge::Simulator& sim) {
          sim.settings().width = w;
          sim.settings().height = h;
        });
      })
      .def("setCameraVFOV", [](P& p, double v) { p.locked([&](navforge::Simulator& sim) { sim.settings().vfov = v; }); })
      .def("setElevationLimits", [](P& p, double lo, double hi) {
        return p.locked([&](navforge::Simulator& sim) { return sim.set_elevation_limits(lo, hi); });
      })
      .def("setRenderingEnabled", [](P& p, bool v) { p.before_init([&](auto& s) { s.rendering = v; }); })
      .def("setDiscretizedViewingAngles", [](P& p, bool v) { p.before_init([&](auto& s) { s.discretized = v; }); })
      .def("setRestrictedNavigation", [](P& p, bool v) { p.before_init([&](auto& s) { s.restricted = v; }); })
      .def("setPreloadingEnabled", [](P& p, bool v) { p.before_init([&](auto& s) { s.preloading = v; }); })
      .def("setDepthEnabled", [](P& p, bool v) { p.before_init([&](auto& s) { s.depth = v; }); })
      .def("setBatchSize", [](P& p, unsigned int v) { p.before_init([&](auto& s) { s.batch_size = v; }); })
      .def("setCacheSize", [](P& p, unsigned int v) { p.before_init([&](auto& s) { s.cache_size = v; }); })
      .def("setSeed", [](P& p, int v) { p.before_init([&](auto& s) { s.seed = v; }); })
      .def("initialize", [](P& p) { p.initialize(false); })
      .def("init", [](P& p) { p.initialize(true); })  // the single-episode API's name
      .def("newEpisode", [](P& p, const std::vector<std::string>& scan, const std::vector<std::string>& vp,
                            const std::vector<double>& heading, const std::vector<double>& elevation) {
        p.new_episode(scan, vp, heading, elevation, false);
      }, py::arg("scanId"), py::arg("viewpointId"), py::arg("heading"), py::arg("elevation"))
      .def("newEpisode", [](P& p, const std::string& scan, const std::string& vp, double heading, double elevation) {
        p.new_episode({scan}, {vp}, {heading}, {elevation}, true);
      }, py::arg("scanId"), py::arg("viewpointId"), py::arg("heading"), py::arg("elevation") = 0.0)
      .def("newRandomEpisode", [](P& p, const std::vector<std::string>& scan) {
        p.locked([&](navforge::Simulator& sim) { sim.new_random_episode(scan); });
      })
      .def("makeAction", [](P& p, const std::vector<int64_t>& index, const std::vector<double>& heading,
                            const std::vector<double>& elevation) {
        p.locked([&](navforge::Simulator& sim) { sim.make_action(index, heading, elevation); });
      })
      .def("makeAction", [](P& p, int64_t index, double heading, double elevation) {
        p.locked([&](navforge::Simulator& sim) { sim.make_action({index}, {heading}, {elevation}); });
      })
      .def("getState", [](P& p) -> py::object {
        PySimulator::Snapshot snap = p.snapshot();
        if (snap.single && snap.states.size() == 1) return py::cast(make_state(p, snap, 0));
        py::list out;
        for (size_t i = 0; i < snap.states.size(); ++i) out.append(make_state(p, snap, i));
        return out;
      })
      .def("close", [](P& p) { p.locked([](navforge::Simulator& sim) { sim.close(); }); })
      .def("resetTimers", [](P&) {})
      .def("timingInfo", [](P&) { return std::string("navforge_sim: no timers\n"); });
}
