// awc_simulate: runs one of four Bullet soft-body scenes (cloth on a sphere,
// flag in wind, pressurized ball, cloth tearing) and writes the soft body's
// surface as a .pvd series of .vtp frames with the solver's node and face
// fields.
// See README.md beside this file.

#include "Scenes.h"
#include "Progress.h"
#include "SeriesWriter.h"
#include "SoftBodyFields.h"
#include "Tearing.h"

#include <BulletSoftBody/btSoftBody.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <time.h>

namespace {

using awc_sim::SceneDefaults;
using awc_sim::SceneOptions;

void printHelp(std::ostream& out) {
  out << "Usage: awc_simulate SCENE [options]\n"
         "       awc_simulate --scene SCENE [options]\n"
         "\n"
         "Runs a Bullet soft-body scene and writes the soft body's surface as a\n"
         "VTK series: OUTPUT/SCENE.pvd, OUTPUT/SCENE_NNNN.vtp (one per frame,\n"
         "triangles, Float32 points; the same connectivity in every frame except\n"
         "in tear, whose mesh changes as it tears), and OUTPUT/SCENE.json (the\n"
         "scene parameters, counts and the frames where the mesh changes).\n"
         "Point arrays, from the solver's state: Velocity (m/s), Acceleration\n"
         "(m/s^2, the velocity change over the frame / dt), Stretch (mean link\n"
         "length / rest length at each node), Pressure (Pa, ball only), Contact\n"
         "(UInt8, 1 where a node touches a rigid body; flag and tear: Pinned, 1\n"
         "where its mass is infinite); cell array AreaRatio (triangle area / its\n"
         "rest area: at frame 0, for tear that of the uncut cloth's part).\n"
         "Units: meters, seconds, kilograms; z is up; the ground, where there is\n"
         "one, is z = 0.\n"
         "Frame k is the state at t = k * dt (frame 0: the initial state), and\n"
         "the .pvd timesteps are these times.  Fixed steps and no randomness:\n"
         "the same command writes the same files.\n"
         "\n"
         "Scenes:\n";
  for (const SceneDefaults& s : awc_sim::sceneDefaults())
    out << "  " << s.name << std::string(8 - std::string(s.name).size(), ' ') << s.summary << "\n";
  out << "\n"
         "Options:\n"
         "  --scene NAME       the scene (or give it as the first argument)\n"
         "  --resolution N     mesh size; its meaning and default per scene:\n";
  for (const SceneDefaults& s : awc_sim::sceneDefaults())
    out << "                       " << s.name << ": " << s.resolutionMeaning << " (default "
        << s.resolution << ", at least " << s.minResolution << ")\n";
  out << "  --frames F         frames written, including frame 0 (default:";
  for (const SceneDefaults& s : awc_sim::sceneDefaults()) out << " " << s.name << " " << s.frames;
  out << ")\n"
         "  --dt SECONDS       simulation time between frames (default 1/60 s)\n"
         "  --substeps S       fixed solver steps per frame, each dt/S long (default:";
  for (const SceneDefaults& s : awc_sim::sceneDefaults()) out << " " << s.name << " " << s.substeps;
  out << ")\n"
         "  --iterations K     position-solver iterations per solver step (default:";
  for (const SceneDefaults& s : awc_sim::sceneDefaults()) out << " " << s.name << " " << s.iterations;
  out << ")\n"
         "  --output DIR       output folder, created if missing (default: ./SCENE)\n"
         "  --writers N        frames written and checked at once, on threads of their\n"
         "                     own (default: one per core beyond the simulation's, 1 to\n"
         "                     3); the files are the same for any N\n"
         "  --progress         a progress line on stderr (frames done, rate, time left)\n"
         "                     even when stderr is not a terminal (it is shown on one)\n"
         "  --quiet            print nothing but errors\n"
         "  --help             this text\n"
         "\n"
         "Example: awc_simulate cloth --resolution 64 --frames 100 --output /tmp/cloth\n";
}

// CPU seconds of the calling thread: unlike wall time, hardly affected by
// other work on the machine.
double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

[[noreturn]] void usageError(const std::string& message) {
  std::cerr << "awc_simulate: " << message << "\n(awc_simulate --help lists the options)\n";
  std::exit(2);
}

long parseInt(const std::string& option, const std::string& value, long lo, long hi) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(value.c_str(), &end, 10);
  if (value.empty() || *end != '\0' || errno != 0 || v < lo || v > hi)
    usageError(option + " needs an integer in [" + std::to_string(lo) + ", " +
               std::to_string(hi) + "], not '" + value + "'");
  return v;
}

double parseDouble(const std::string& option, const std::string& value) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(value.c_str(), &end);
  if (value.empty() || *end != '\0' || errno != 0 || !std::isfinite(v) || v <= 0 || v > 10)
    usageError(option + " needs a number of seconds in (0, 10], not '" + value + "'");
  return v;
}

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    out += c;
  }
  return out + "\"";
}

} // namespace

int main(int argc, char** argv) {
  std::string sceneName, output;
  SceneOptions opt;
  bool quiet = false, progressAlways = false;
  int writers = 0;

  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usageError(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "--help" || arg == "-h") {
      printHelp(std::cout);
      return 0;
    } else if (arg == "--scene") {
      sceneName = value();
    } else if (arg == "--resolution") {
      opt.resolution = static_cast<int>(parseInt(arg, value(), 1, 100000));
    } else if (arg == "--frames") {
      opt.frames = static_cast<int>(parseInt(arg, value(), 1, 1000000));
    } else if (arg == "--dt") {
      opt.dt = parseDouble(arg, value());
    } else if (arg == "--substeps") {
      opt.substeps = static_cast<int>(parseInt(arg, value(), 1, 10000));
    } else if (arg == "--iterations") {
      opt.iterations = static_cast<int>(parseInt(arg, value(), 1, 1000));
    } else if (arg == "--writers") {
      writers = static_cast<int>(parseInt(arg, value(), 1, 64));
    } else if (arg == "--output") {
      output = value();
    } else if (arg == "--quiet") {
      quiet = true;
    } else if (arg == "--progress") {
      progressAlways = true;
    } else if (!arg.empty() && arg[0] != '-' && sceneName.empty()) {
      sceneName = arg;
    } else {
      usageError("unknown argument '" + arg + "'");
    }
  }
  if (sceneName.empty()) usageError("no scene given (cloth, flag, ball or tear)");
  const SceneDefaults* defaults = awc_sim::findScene(sceneName);
  if (!defaults) usageError("unknown scene '" + sceneName + "' (cloth, flag, ball or tear)");
  if (opt.resolution < 0) opt.resolution = defaults->resolution;
  if (opt.resolution < defaults->minResolution)
    usageError("--resolution for " + sceneName + " must be at least " +
               std::to_string(defaults->minResolution));
  if (opt.frames < 0) opt.frames = defaults->frames;
  if (opt.dt < 0) opt.dt = defaults->dt;
  if (opt.substeps < 0) opt.substeps = defaults->substeps;
  if (opt.iterations < 0) opt.iterations = defaults->iterations;
  if (output.empty()) output = sceneName;

  try {
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    std::unique_ptr<awc_sim::Scene> scene = awc_sim::buildScene(sceneName, opt);
    btSoftBody* body = scene->body();

    awc_sim::SeriesWriter writer(output, sceneName, opt.frames, writers);
    awc_sim::SoftBodyFields fields(*body, scene->nodeFlag, opt.dt, scene->tearing.get());
    double simSeconds = 0, simCpuSeconds = 0, writeSeconds = 0, writeCpuSeconds = 0;
    const double h = opt.dt / opt.substeps;
    std::vector<std::string> pointArrays, cellArrays; // names, for the side file

    // Frame 0's Acceleration is frame 1's (the velocity change over the first
    // frame), so frame 0 waits for frame 1; a one-frame run simulates frame 1
    // for it all the same.
    awc_sim::FrameData frame0;
    // The mesh of frame 0, then of each frame whose mesh differs from the
    // frame before (the tear scene): frame, points, triangles.
    std::vector<std::array<size_t, 3>> meshes;
    // Held, not just its address: a new list could reuse a freed one's.
    std::shared_ptr<const awc_sim::Triangles> lastMesh;
    awc_cli::Progress progress("awc_simulate " + sceneName, size_t(opt.frames),
                               quiet ? awc_cli::Progress::Mode::Never
                               : progressAlways ? awc_cli::Progress::Mode::Always
                                                : awc_cli::Progress::Mode::Auto);
    for (int frame = 0; frame < std::max(opt.frames, 2); ++frame) {
      if (frame > 0) {
        const auto s0 = Clock::now();
        const double c0 = threadCpuSeconds();
        for (int k = 0; k < opt.substeps; ++k)
          scene->step((frame - 1) * opt.dt + k * h, h);
        simCpuSeconds += threadCpuSeconds() - c0;
        simSeconds += std::chrono::duration<double>(Clock::now() - s0).count();
      }
      awc_sim::FrameData data = fields.capture(*body);
      const std::string bad = awc_sim::SoftBodyFields::nonFinite(data);
      if (!bad.empty())
        throw std::runtime_error("the simulation diverged (non-finite " + bad + ") at frame " +
                                 std::to_string(frame));
      if (data.triangles != lastMesh && frame < opt.frames)
        meshes.push_back({static_cast<size_t>(frame), data.xyz.size() / 3, data.triangles->size()});
      lastMesh = data.triangles;
      if (frame == 0) {
        for (const auto& a : data.pointArrays) pointArrays.push_back(a.name);
        for (const auto& a : data.cellArrays) cellArrays.push_back(a.name);
        frame0 = std::move(data);
        continue;
      }
      if (frame == 1) {
        fields.copyAcceleration(frame0);
        writer.writeFrame(0.0, std::move(frame0));
      }
      if (frame < opt.frames) writer.writeFrame(frame * opt.dt, std::move(data));
      // Frames simulated and handed to the writers (frame 0 goes with 1).
      progress.update(size_t(std::min(frame + 1, opt.frames)));
    }
    writer.finish();
    progress.finish();
    writeSeconds = writer.writeSeconds();
    writeCpuSeconds = writer.writeCpuSeconds();
    const double totalSeconds = std::chrono::duration<double>(Clock::now() - t0).count();

    // Side file: what was simulated, for tests, renders and the README.
    const std::string jsonPath =
      (std::filesystem::path(output) / (sceneName + ".json")).string();
    {
      std::ofstream js(jsonPath, std::ios::trunc);
      js << "{\n  \"scene\": " << jsonString(sceneName)
         << ",\n  \"description\": " << jsonString(defaults->summary)
         << ",\n  \"engine\": \"Bullet " << BT_BULLET_VERSION / 100 << "." << BT_BULLET_VERSION % 100
         << " soft body (btSoftRigidDynamicsWorld)\""
         << ",\n  \"resolution\": " << opt.resolution
         << ",\n  \"frames\": " << opt.frames
         << ",\n  \"points\": " << meshes.front()[1]
         << ",\n  \"triangles\": " << meshes.front()[2]
         << ",\n  \"end_time\": " << (opt.frames - 1) * opt.dt;
      auto names = [&](const std::vector<std::string>& list) {
        std::string out = "[";
        for (size_t i = 0; i < list.size(); ++i) out += (i ? ", " : "") + jsonString(list[i]);
        return out + "]";
      };
      // Where the mesh changes: [frame, points, triangles] of frame 0 and of
      // every frame whose mesh is not the one of the frame before.
      js << ",\n  \"meshes\": [";
      for (size_t i = 0; i < meshes.size(); ++i)
        js << (i ? ", " : "") << "[" << meshes[i][0] << ", " << meshes[i][1] << ", " << meshes[i][2] << "]";
      js << "]";
      js << ",\n  \"point_arrays\": " << names(pointArrays)
         << ",\n  \"cell_arrays\": " << names(cellArrays);
      for (const auto& [key, value] : scene->params)
        js << ",\n  " << jsonString(key) << ": " << value;
      if (scene->tearing)
        js << ",\n  \"cuts\": " << scene->tearing->cuts()
           << ",\n  \"node_splits\": " << scene->tearing->splits();
      char timing[300];
      std::snprintf(timing, sizeof timing,
                    ",\n  \"wall_seconds\": {\"simulate\": %.3f, \"write\": %.3f, \"total\": %.3f}"
                    ",\n  \"cpu_seconds\": {\"simulate\": %.3f, \"write\": %.3f}"
                    ",\n  \"writer_threads\": %d\n}\n",
                    simSeconds, writeSeconds, totalSeconds, simCpuSeconds, writeCpuSeconds,
                    writer.threads());
      js << timing;
      if (!js.flush()) throw std::runtime_error("cannot write '" + jsonPath + "'");
    }

    if (!quiet) {
      std::printf("%s: %zu points, %zu triangles, %d frames (t = 0 .. %.4g s, dt %.6g s, "
                  "%d substeps, %d iterations)\n",
                  sceneName.c_str(), meshes.front()[1], meshes.front()[2], opt.frames,
                  (opt.frames - 1) * opt.dt, opt.dt, opt.substeps, opt.iterations);
      if (meshes.size() > 1) {
        std::printf("%s: the mesh changes at %zu frames:", sceneName.c_str(), meshes.size() - 1);
        for (size_t i = 1; i < meshes.size(); ++i)
          std::printf("%s %zu (%zu points, %zu triangles)", i > 1 ? "," : "", meshes[i][0],
                      meshes[i][1], meshes[i][2]);
        std::printf("\n");
      }
      std::printf("%s: wrote %s (%.1f MB)\n", sceneName.c_str(), writer.pvdPath().c_str(),
                  static_cast<double>(writer.bytesWritten()) / 1e6);
      std::printf("%s: wall time %.2f s; simulate %.2f s (CPU %.2f s), write+verify %.2f s "
                  "(CPU %.2f s, on %d thread%s of its own)\n",
                  sceneName.c_str(), totalSeconds, simSeconds, simCpuSeconds, writeSeconds,
                  writeCpuSeconds, writer.threads(), writer.threads() == 1 ? "" : "s");
    }
  } catch (const std::exception& e) {
    std::cerr << "awc_simulate: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
