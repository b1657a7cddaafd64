// navforge_sim's Python entry points, as a Python program calls them: the module's own source
// (sim/python/navforge_sim.cpp) is compiled into this binary as an embedded module of an embedded
// interpreter, and each input is two call sequences that two Python threads run at once on one
// Simulator: every setter, initialize/init, both newEpisode forms, newRandomEpisode, both
// makeAction forms, getState (its states checked), close; good and bad arguments; rendering on
// (tiny skyboxes written at start-up) and off; batches of 1-9, so calls that keep the GIL and
// calls that release it. Python may see only the exceptions MatterSim raises (ValueError,
// IndexError, RuntimeError, TypeError); any other exception, a failed check, a crash, a sanitizer
// report or a hang (libFuzzer's -timeout) is a finding.
//
// Input: 4 bytes a call: the call (byte 0: its low bit picks the thread), and three argument bytes.
#include <pybind11/embed.h>

#include <cstdlib>
#include <filesystem>

#include "fuzz_util.h"
#include "navforge/views/skybox.h"

namespace py = pybind11;

// No leak checks here: the interpreter is never finalized (CPython cannot be restarted), so what
// it, numpy and OpenSSL hold until exit would be reported; the core's leaks are fuzz_sim's to find.
extern "C" const char* __asan_default_options() { return "detect_leaks=0"; }

namespace {

const char* kDriver = R"PY(
import math
import threading
import navforge_sim as MatterSim

ALLOWED = (ValueError, IndexError, RuntimeError, TypeError)
SCANS = ["line", "nowhere"]
VIEWPOINTS = ["a", "b", "c", "zz"]
GRAPH = set(VIEWPOINTS[:3])  # the line world's viewpoints ("zz" is not one)

def check(sim):
    st = sim.getState()
    for s in (st if isinstance(st, list) else [st]):
        if s.scanId == "" and s.location.viewpointId == "" and s.step == 0:
            continue  # initialized, no episode yet: MatterSim's blank states
        assert s.scanId == "line", f"scan {s.scanId!r} at {s.location.viewpointId!r}, step {s.step}"
        assert s.location.viewpointId in GRAPH, s.location.viewpointId
        assert 0 <= s.viewIndex < 36, s.viewIndex
        assert 0 <= s.heading < 2 * math.pi and math.isfinite(s.elevation), (s.heading, s.elevation)
        for loc in s.navigableLocations:
            assert loc.viewpointId in GRAPH, loc.viewpointId
        if s.rgb is not None:
            assert s.rgb.ndim == 3 and s.rgb.shape[2] == 3, s.rgb.shape

def call(sim, world, images, op, a, b, c):
    n = b % 4
    if op == 0: sim.setNavGraphPath(world if a & 3 else world + "/nowhere")
    elif op == 1: sim.setDatasetPath(images if a & 3 else "/nowhere")
    elif op == 2: sim.setRenderingEnabled(bool(a & 1))
    elif op == 3: sim.setCameraResolution([8, 16, 0, -1][a % 4], [6, 12, 0][b % 3])
    elif op == 4: sim.setCameraVFOV((a - 64) / 50)
    elif op == 5: sim.setDiscretizedViewingAngles(bool(a & 1))
    elif op == 6: sim.setBatchSize([1, 2, 8, 9, 0][a % 5])
    elif op == 7: sim.setRestrictedNavigation(bool(a & 1))
    elif op == 8: sim.setElevationLimits((a - 128) / 50, (b - 128) / 50)
    elif op == 9: sim.initialize()
    elif op == 10: sim.init()
    elif op == 11:
        sim.newEpisode([SCANS[a >> 7]] * n, [VIEWPOINTS[(a + i) % 4] for i in range(n)],
                       [(c - 128) / 20] * n, [(b - 128) / 100] * n)
    elif op == 12: sim.newEpisode(SCANS[a >> 7], VIEWPOINTS[a % 4], (c - 128) / 20, (b - 128) / 100)
    elif op == 13: sim.newRandomEpisode([SCANS[a >> 7]] * n)
    elif op == 14: sim.makeAction([a % 5 - 1] * n, [(c - 128) / 50] * n, [(b - 128) / 50] * n)
    elif op == 15: sim.makeAction(a % 5 - 1, (c - 128) / 50, (b - 128) / 50)
    elif op == 16: check(sim)
    elif op == 17: sim.close()
    elif op == 18: sim.setFeaturesPath(world)  # not a feature store: refused when initialized
    elif op == 19:
        sim.setCacheSize(a)
        sim.setSeed(b)
        sim.setPreloadingEnabled(bool(c & 1))
    elif op == 20: sim.setDepthEnabled(bool(a & 1))
    elif op == 21:
        st = sim.getState()
        (st[0] if isinstance(st, list) else st).depth
    else: sim.resetTimers(); sim.timingInfo()

def run(world, images, programs):
    sim = MatterSim.Simulator()
    bad = []
    def worker(ops):
        for op in ops:
            try:
                call(sim, world, images, *op)
            except ALLOWED:
                pass
            except BaseException as e:
                bad.append(f"call {op}: {e!r}")
                return
    threads = [threading.Thread(target=worker, args=(p,)) for p in programs]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return bad
)PY";

constexpr int kCalls = 23;

// 16x16 faces of one colour per viewpoint: enough for the renderer to run.
std::string write_skyboxes() {
  const std::string images = navforge::fuzz::scratch_folder("images");
  const std::string dir = navforge::skybox_dir(images, "line");
  std::filesystem::create_directories(dir);
  int k = 0;
  for (const char* vp : {"a", "b", "c"}) {
    navforge::Skybox sky;
    for (int f = 0; f < 6; ++f) sky.faces[f] = cv::Mat(16, 16, CV_8UC3, cv::Scalar(40 * f, 80 * k, 255 - 40 * f));
    navforge::write_skybox(dir, vp, sky, navforge::SkyboxLayout::kFaces);
    ++k;
  }
  return images;
}

struct Interpreter {
  py::scoped_interpreter interpreter;
  py::object run;
  std::string images;
  Interpreter() : images(write_skyboxes()) {
    py::dict scope;
    py::exec(kDriver, scope);
    run = scope["run"];
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static Interpreter* python = new Interpreter;  // never finalized: CPython cannot be restarted
  py::list programs;
  programs.append(py::list());
  programs.append(py::list());
  navforge::fuzz::Bytes in(data, size);
  for (int i = 0; i < 64 && !in.empty(); ++i) {
    const uint8_t op = in.byte();
    const int a = in.byte(), b = in.byte(), c = in.byte();
    programs[op & 1].cast<py::list>().append(py::make_tuple((op >> 1) % kCalls, a, b, c));
  }
  py::list bad = python->run(NAVFORGE_FUZZ_WORLD, python->images, programs);
  if (!bad.empty()) {
    for (auto item : bad) std::fprintf(stderr, "fuzz_python: %s\n", py::str(item).cast<std::string>().c_str());
    std::abort();
  }
  return 0;
}
