// hqd: command-line front end of the library.
//
//   hqd info MESH
//   hqd generate --genus G [--resolution N] [--subdivide K] --out MESH.obj   (G 1..10, N >= 4, default 32; K 0..4)
//   hqd loops MESH [--mode handles|tunnels|pants|greedy] [--count K] [--out LOOPS.json]
//   hqd foliate MESH --loops LOOPS.json|auto[:handles|tunnels|pants] [--diffusion three-step|gtp] [--tol T] [--max-moves N]
//               [--solver fast|whitehead] [--triangulation auto|intrinsic|clamp] [--coarse-to-fine auto|subdivision|off]
//               [--report REPORT.json] [--foliation-out F.json] [--quiet]
//   hqd param MESH --loops LOOPS.json|auto[:handles|tunnels|pants] --out OUT.obj [--v-method lsq|dual]
//               [--diffusion three-step|gtp] [--tol T] [--max-moves N] [--solver fast|whitehead]
//               [--triangulation auto|intrinsic|clamp] [--coarse-to-fine auto|subdivision|off] [--poles cones|error]
//               [--report REPORT.json] [--uv-svg LAYOUT.svg] [--quiet]
//
// --tol: a finite number > 0 (default 1e-7); --max-moves: a total move cap >= 1, or 0 for the
// default (20000 per vertex).
// --coarse-to-fine: with the fast solver, the run starts from a coarser mesh's foliation: the
// one the mesh is a 1-to-4 split of (subdivision.h), else an intrinsic coarsening of it
// (coarsening.h); subdivision: only the former; off: always from F(0).
// --poles: what param does with poles the diffusion leaves: cones (default; cone points of angle
// pi in the UVs, with a warning) or error.
// Exit codes: 0 ok, 2 bad input (one line "error: ..." on stderr), 1 the solver did not reach a
// result (param: poles left by a diffusion that did not converge, poles inside faces, or any
// pole with --poles error) or an internal error.  A failing foliate or param still writes its
// --report, {"ok": false, ..., "error": {"kind", "message"}}; a successful one has "ok": true.
// On Linux with glibc, where the kernel gives transparent huge pages only on request ("madvise"),
// loops, foliate and param start themselves once more with GLIBC_TUNABLES=glibc.malloc.hugetlb=1
// (see run_on_huge_pages); GLIBC_TUNABLES naming glibc.malloc.hugetlb (=0 to opt out) skips that.
#include "hqd/errors.h"
#include "hqd/generate.h"
#include "hqd/loop_search.h"
#include "hqd/natural_coords.h"
#include "hqd/uv_output.h"
#include "hqd/parameterize.h"
#include "hqd/pipeline.h"
#include "hqd/report.h"
#include "hqd/subdivision.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace {

const char* kUsage =
    "usage:\n"
    "  hqd info MESH\n"
    "  hqd generate --genus G [--resolution N] [--subdivide K] --out MESH.obj   (G 1..10, N >= 4, default 32; K 0..4)\n"
    "  hqd loops MESH [--mode handles|tunnels|pants|greedy] [--count K] [--out LOOPS.json]\n"
    "  hqd foliate MESH --loops LOOPS.json|auto[:handles|tunnels|pants] [--diffusion three-step|gtp] [--tol T]\n"
    "              [--max-moves N] [--solver fast|whitehead] [--triangulation auto|intrinsic|clamp]\n"
    "              [--coarse-to-fine auto|subdivision|off] [--report REPORT.json] [--foliation-out F.json] [--quiet]\n"
    "  hqd param MESH --loops LOOPS.json|auto[:handles|tunnels|pants] --out OUT.obj [--v-method lsq|dual]\n"
    "              [--diffusion three-step|gtp] [--tol T] [--max-moves N] [--solver fast|whitehead]\n"
    "              [--triangulation auto|intrinsic|clamp] [--coarse-to-fine auto|subdivision|off] [--poles cones|error]\n"
    "              [--report REPORT.json] [--uv-svg LAYOUT.svg] [--quiet]\n"
    "  (--tol T: finite, > 0, default 1e-7; --max-moves N: 0, the default, means 20000 per vertex)\n"
    "  hqd COMMAND --help: the command's options\n";

// `hqd COMMAND --help`: the command's usage line and what its options do.
const char* kRunOptionsHelp =
    "  --loops LOOPS.json   the loops file: {\"loops\": [{\"vertices\": [...], \"weight\": w, \"name\": ...}]}\n"
    "  --loops auto[:MODE]  loops found automatically, MODE handles (default), tunnels or pants; where a\n"
    "                       converged run from them leaves poles, the nearest loops get a quarter of their\n"
    "                       weight and the run is redone once\n"
    "  --diffusion D        three-step (default, the paper's) or gtp (the baseline)\n"
    "  --tol T              relative step tolerance of the diffusion, finite and > 0 (default 1e-7)\n"
    "  --max-moves N        cap on the Whitehead moves in all; a run that reaches it stops unconverged\n"
    "                       (0, the default: 20000 per vertex)\n"
    "  --solver S           fast (default: sparse solves between rounds of moves) or whitehead (moves only)\n"
    "  --triangulation T    auto (default: intrinsic Delaunay, the input's with clamped weights where that\n"
    "                       does better), intrinsic or clamp\n"
    "  --coarse-to-fine C   auto (default), subdivision (only a mesh that is a 1-to-4 split) or off (from F(0))\n"
    "  --report R.json      the run's numbers (also written when the run fails)\n"
    "  --quiet              no progress lines (the summary line and warnings stay)\n";

std::string command_help(const std::string& cmd) {
  if (cmd == "info")
    return "usage: hqd info MESH\n"
           "Prints the mesh's counts and checks as JSON: vertices, faces, edges, genus, components,\n"
           "boundary_loops, non_manifold_edges/vertices, degenerate_faces, non_delaunay_edges.\n";
  if (cmd == "generate")
    return "usage: hqd generate --genus G [--resolution N] [--subdivide K] --out MESH.obj\n"
           "A procedural closed surface of genus G.\n"
           "  --genus G        1 to 10\n"
           "  --resolution N   >= 4 (default 32), about N + 1 edges around a tube\n"
           "  --subdivide K    0 to 4: split every triangle into four at its edge midpoints K times\n"
           "  --out MESH.obj   the mesh file to write\n";
  if (cmd == "loops")
    return "usage: hqd loops MESH [--mode handles|tunnels|pants|greedy] [--count K] [--out LOOPS.json]\n"
           "An admissible loop system, as a loops file (stdout without --out).\n"
           "  --mode handles   g disjoint loops, one around each handle (default)\n"
           "  --mode tunnels   g disjoint loops, the i-th crossing the i-th handle loop once\n"
           "  --mode pants     3g - 3 disjoint loops cutting the surface into pairs of pants (1 at genus 1)\n"
           "  --mode greedy    the first K admissible loops among the shortest candidates (--count K,\n"
           "                   1 to 3g - 3; --count alone means greedy)\n"
           "  --out LOOPS.json the file to write\n";
  if (cmd == "foliate")
    return std::string(
               "usage: hqd foliate MESH --loops LOOPS.json|auto[:MODE] [--diffusion three-step|gtp] [--tol T]\n"
               "              [--max-moves N] [--solver fast|whitehead] [--triangulation auto|intrinsic|clamp]\n"
               "              [--coarse-to-fine auto|subdivision|off] [--report REPORT.json] [--foliation-out F.json]\n"
               "              [--quiet]\n"
               "The harmonic measured foliation of the loops' class (the diffusion alone).\n") +
           kRunOptionsHelp + "  --foliation-out F.json  the edge values\n";
  if (cmd == "param")
    return std::string(
               "usage: hqd param MESH --loops LOOPS.json|auto[:MODE] --out OUT.obj [--v-method lsq|dual]\n"
               "              [--diffusion three-step|gtp] [--tol T] [--max-moves N] [--solver fast|whitehead]\n"
               "              [--triangulation auto|intrinsic|clamp] [--coarse-to-fine auto|subdivision|off]\n"
               "              [--poles cones|error] [--report REPORT.json] [--uv-svg LAYOUT.svg] [--quiet]\n"
               "The foliation's natural coordinates u + i v as UVs: the input's vertices and faces with\n"
               "per-corner vt, the zeros as cone points.\n") +
           kRunOptionsHelp +
           "  --out OUT.obj        the mesh with its UVs (must end in .obj)\n"
           "  --v-method M         lsq (default, exactly seamless) or dual (the paper's Algorithm 3)\n"
           "  --poles P            cones (default: poles a converged run leaves become cone points of angle\n"
           "                       pi, with a warning) or error (refuse, exit 1)\n"
           "  --uv-svg LAYOUT.svg  a picture of the UV layout\n";
  return "";
}

struct Args {
  std::vector<std::string> positional;
  std::map<std::string, std::string> named;
  bool has(const std::string& k) const { return named.count(k) > 0; }
  std::string get(const std::string& k, const std::string& def = "") const {
    auto it = named.find(k);
    return it == named.end() ? def : it->second;
  }
};

// The options of foliate and param; write_failure_report reads a command line with them too.
const std::vector<std::string> kRunFlags = {"quiet"};
const std::vector<std::string> kFoliateOptions = {"loops",  "diffusion", "tol",    "max-moves",
                                                  "triangulation", "solver", "coarse-to-fine", "report", "foliation-out"};
const std::vector<std::string> kParamOptions = {"loops",  "diffusion", "tol",    "max-moves", "triangulation", "solver", "coarse-to-fine",
                                                "v-method", "out",     "report", "uv-svg",    "poles"};

// Set once a successful run has written its --report: a later failure (another output that
// cannot be written) must not replace it.
bool g_report_written = false;

Args parse(int argc, char** argv, const std::vector<std::string>& flags, const std::vector<std::string>& options) {
  Args a;
  for (int i = 2; i < argc; ++i) {
    std::string s = argv[i];
    if (s.rfind("--", 0) == 0) {
      const std::string k = s.substr(2);
      if (std::find(flags.begin(), flags.end(), k) != flags.end()) {
        a.named[k] = "1";
      } else if (std::find(options.begin(), options.end(), k) != options.end()) {
        if (i + 1 >= argc) throw hqd::InvalidInput("option --" + k + " needs a value");
        a.named[k] = argv[++i];
      } else {
        throw hqd::InvalidInput("unknown option --" + k);
      }
    } else {
      a.positional.push_back(s);
    }
  }
  return a;
}

double to_double(const std::string& s, const std::string& what) {
  try {
    size_t n = 0;
    double x = std::stod(s, &n);
    if (n != s.size()) throw std::invalid_argument(s);
    return x;
  } catch (const std::out_of_range&) {
    throw hqd::InvalidInput(what + " is out of range, got '" + s + "'");
  } catch (const std::exception&) {
    throw hqd::InvalidInput(what + " must be a number, got '" + s + "'");
  }
}
long long to_int(const std::string& s, const std::string& what) {
  try {
    size_t n = 0;
    long long x = std::stoll(s, &n);
    if (n != s.size()) throw std::invalid_argument(s);
    return x;
  } catch (const std::out_of_range&) {
    throw hqd::InvalidInput(what + " is out of range, got '" + s + "'");
  } catch (const std::exception&) {
    throw hqd::InvalidInput(what + " must be an integer, got '" + s + "'");
  }
}

void write_json(const nlohmann::json& j, const std::string& path) {
  // Messages and paths may hold bytes that are not UTF-8: replaced, never an exception.
  const std::string text = j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace);
  std::ofstream out(path);
  if (!out) throw hqd::InvalidInput("cannot write '" + path + "'");
  out << text << "\n";
}

/// Whether two paths name one file (`./m.obj` and `m.obj`, a link and its target).  Never throws.
bool same_file(const std::string& x, const std::string& y) noexcept {
  namespace fs = std::filesystem;
  try {
    std::error_code ec;
    if (fs::exists(x, ec) && fs::exists(y, ec)) return fs::equivalent(x, y, ec);
    return fs::weakly_canonical(x, ec) == fs::weakly_canonical(y, ec);
  } catch (...) {
    return x == y;
  }
}

/// The report of a foliate or param run that failed: {"ok": false, "command", "mesh" (the first
/// argument that is neither an option nor an option's value; absent if none), "error": {"kind",
/// "message"}, "exit_status"}.  Kinds: invalid_input, topology, solver, cancelled, internal.
/// The command line is read with the command's own option table (an unknown option takes no
/// value), the last --report winning, as in parse().  Not written where there is no --report,
/// where it names the mesh or another file of the command line (a failure never overwrites an
/// input), or after the run's own report was written; a report that cannot be written is
/// skipped (the error line on stderr already says what failed).  Never throws.
void write_failure_report(int argc, char** argv, const std::string& kind, const std::string& message, int status) noexcept {
  try {
    if (g_report_written) return;
    const std::string cmd = argv[1];
    const auto& options = cmd == "param" ? kParamOptions : kFoliateOptions;
    std::string path, mesh;
    std::vector<std::string> others;  // the values of the other options that name files
    for (int i = 2; i < argc; ++i) {
      const std::string s = argv[i];
      if (s.rfind("--", 0) != 0) {
        if (mesh.empty()) mesh = s;
        continue;
      }
      const std::string k = s.substr(2);
      if (std::find(options.begin(), options.end(), k) == options.end() || i + 1 >= argc) continue;
      const std::string value = argv[++i];
      if (k == "report") path = value;
      else others.push_back(value);
    }
    if (path.empty() || (!mesh.empty() && same_file(path, mesh))) return;
    for (const auto& other : others)
      if (same_file(path, other)) return;
    nlohmann::json j = {{"ok", false},
                        {"command", cmd},
                        {"error", {{"kind", kind}, {"message", message}}},
                        {"exit_status", status}};
    if (!mesh.empty()) j["mesh"] = mesh;
    const std::string text = j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace);
    std::ofstream out(path);
    if (out) out << text << "\n";
  } catch (...) {
  }
}

std::string one_mesh(const Args& a) {
  if (a.positional.size() != 1) throw hqd::InvalidInput("expected exactly one mesh file");
  return a.positional[0];
}

/// Checked before a run, so a long run does not end in an output it cannot write, and a run
/// that works does not replace what it read: each output option given (`outputs`) must name a
/// file in a folder that exists, not a folder, not the mesh or the loops file read, and not the
/// file of another output.
void check_outputs(const Args& a, const std::vector<std::string>& outputs) {
  namespace fs = std::filesystem;
  std::vector<std::string> inputs = a.positional;
  const std::string loops = a.get("loops");
  if (!loops.empty() && loops != "auto" && loops.rfind("auto:", 0) != 0) inputs.push_back(loops);
  std::vector<std::string> seen;
  for (const auto& k : outputs) {
    if (!a.has(k)) continue;
    const std::string path = a.get(k);
    std::error_code ec;
    if (path.empty()) throw hqd::InvalidInput("--" + k + " needs a file name");
    if (fs::is_directory(path, ec)) throw hqd::InvalidInput("--" + k + " '" + path + "' is a folder, not a file");
    const fs::path folder = fs::path(path).parent_path();
    if (!folder.empty() && !fs::is_directory(folder, ec))
      throw hqd::InvalidInput("cannot write '" + path + "': there is no folder '" + folder.string() + "'");
    for (const auto& in : inputs)
      if (same_file(path, in)) throw hqd::InvalidInput("--" + k + " '" + path + "' is an input of this command; name another file");
    for (const auto& other : seen)
      if (same_file(path, a.get(other)))
        throw hqd::InvalidInput("--" + k + " and --" + other + " name the same file '" + path + "'");
    seen.push_back(k);
  }
}

int cmd_info(int argc, char** argv) {
  Args a = parse(argc, argv, {}, {});
  const auto soup = hqd::read_soup(one_mesh(a));
  std::cout << hqd::mesh_report_json(hqd::check_soup(soup)).dump(2) << "\n";
  return 0;
}

int cmd_generate(int argc, char** argv) {
  Args a = parse(argc, argv, {}, {"genus", "resolution", "subdivide", "out"});
  if (!a.has("out")) throw hqd::InvalidInput("generate needs --out MESH.obj");
  check_outputs(a, {"out"});
  if (!a.has("genus")) throw hqd::InvalidInput("generate needs --genus G");
  hqd::GenerateOptions o;
  o.genus = static_cast<int>(to_int(a.get("genus"), "--genus"));
  o.resolution = static_cast<int>(to_int(a.get("resolution", "32"), "--resolution"));
  const long long splits = to_int(a.get("subdivide", "0"), "--subdivide");
  if (splits < 0 || splits > 4) throw hqd::InvalidInput("--subdivide must be 0 to 4, got '" + a.get("subdivide") + "'");
  hqd::TriMesh mesh = hqd::generate_surface(o);
  if (static_cast<double>(mesh.n_vertices()) * std::pow(4.0, static_cast<double>(splits)) > 2e6)
    throw hqd::InvalidInput("--subdivide " + a.get("subdivide") + " would make more than about 2M vertices from " +
                            std::to_string(mesh.n_vertices()));
  // --subdivide K: K midpoint splits (the same surface, 4^K times the faces; subdivision.h).
  for (long long i = 0; i < splits; ++i) {
    const hqd::MeshSoup s = hqd::soup_of(mesh);
    mesh = hqd::build_mesh(hqd::subdivide_midpoints(s, hqd::build_connectivity(mesh)));
  }
  if (!OpenMesh::IO::write_mesh(mesh, a.get("out"), OpenMesh::IO::Options(), 12))
    throw hqd::InvalidInput("cannot write '" + a.get("out") + "'");
  std::cout << "wrote " << a.get("out") << ": genus " << o.genus << ", " << mesh.n_vertices() << " vertices, "
            << mesh.n_faces() << " faces\n";
  return 0;
}

// Loops for a mesh: "handles" / "tunnels" (automatic_loops), or "greedy" (the first K
// admissible candidates, shortest first within each root).
std::vector<hqd::Loop> find_loops(const hqd::LoadedMesh& loaded, const std::string& mode, int count) {
  const int g = loaded.report.genus;
  const auto conn = hqd::build_connectivity(loaded.mesh);
  if (mode != "greedy") {
    hqd::AutoLoopOptions o;
    o.mode = hqd::parse_auto_loop_mode(mode);
    return hqd::automatic_loops(loaded.mesh, conn, g, o);
  }
  const int max_count = g == 1 ? 1 : 3 * g - 3;
  if (count < 1 || count > max_count)
    throw hqd::InvalidInput("--count must be between 1 and " + std::to_string(max_count) + " for genus " + std::to_string(g));
  const auto candidates = hqd::candidate_loops(loaded.mesh, conn);
  std::vector<int> order(candidates.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  auto loops = hqd::greedy_admissible(conn, g, candidates, order, count);
  if (static_cast<int>(loops.size()) < count)
    throw hqd::TopologyError("found only " + std::to_string(loops.size()) + " admissible loops of " + std::to_string(count));
  return loops;
}

int cmd_loops(int argc, char** argv) {
  Args a = parse(argc, argv, {}, {"mode", "count", "out"});
  check_outputs(a, {"out"});
  const auto loaded = hqd::load_mesh(one_mesh(a));
  const std::string mode = a.get("mode", a.has("count") ? "greedy" : "handles");
  if (mode != "handles" && mode != "tunnels" && mode != "pants" && mode != "greedy")
    throw hqd::InvalidInput("--mode must be handles, tunnels, pants or greedy, got '" + mode + "'");
  if (a.has("count") && mode != "greedy") throw hqd::InvalidInput("--count applies only to --mode greedy");
  const auto loops = find_loops(loaded, mode, static_cast<int>(to_int(a.get("count", "1"), "--count")));
  nlohmann::json j = {{"loops", nlohmann::json::array()}};
  for (const auto& L : loops) j["loops"].push_back({{"vertices", L.vertices}, {"weight", L.weight}});
  if (a.has("out")) write_json(j, a.get("out"));
  else std::cout << j.dump() << "\n";
  return 0;
}

struct FoliateRun {
  hqd::LoadedMesh loaded;
  std::vector<hqd::Loop> loops;      // empty with --loops auto for param: parameterize finds them
  hqd::AutoLoopOptions auto_loops;   // --loops auto[:MODE]
  std::string shortfall;             // the automatic loops' warning, if any
  bool automatic = false;            // --loops auto[:MODE]
  hqd::FoliateOptions options;
  std::string method;
  bool quiet = false;
  bool tty = false;
  std::shared_ptr<bool> progress_printed = std::make_shared<bool>(false);  // a progress line was written
  /// Ends the redrawn progress line on a terminal, if one was written.
  void end_progress() const {
    if (tty && *progress_printed) std::fprintf(stderr, "\n");
  }
};

// Parses the options shared by foliate and param, loads the mesh and reads the loops, or finds
// them (--loops auto[:MODE]) if `find_auto`.
FoliateRun prepare_foliate(const Args& a, bool find_auto) {
  FoliateRun run;
  const std::string mesh_path = one_mesh(a);
  if (!a.has("loops")) throw hqd::InvalidInput("--loops LOOPS.json (or --loops auto) is required");
  hqd::FoliateOptions& o = run.options;
  run.method = a.get("diffusion", "three-step");
  if (run.method == "three-step") o.diffusion.method = hqd::DiffusionMethod::ThreeStep;
  else if (run.method == "gtp") o.diffusion.method = hqd::DiffusionMethod::Gtp;
  else throw hqd::InvalidInput("--diffusion must be three-step or gtp, got '" + run.method + "'");
  if (a.has("tol")) {
    o.diffusion.tolerance = to_double(a.get("tol"), "--tol");
    if (!std::isfinite(o.diffusion.tolerance) || !(o.diffusion.tolerance > 0.0))
      throw hqd::InvalidInput("--tol must be a finite positive number, got '" + a.get("tol") + "'");
  }
  if (a.has("max-moves")) {
    o.diffusion.max_moves = to_int(a.get("max-moves"), "--max-moves");
    if (o.diffusion.max_moves < 0)
      throw hqd::InvalidInput("--max-moves must be a positive integer (or 0 for the default), got '" + a.get("max-moves") + "'");
  }
  const std::string solver = a.get("solver", "fast");
  if (solver == "fast") o.diffusion.solver = hqd::DiffusionSolver::Fast;
  else if (solver == "whitehead") o.diffusion.solver = hqd::DiffusionSolver::Whitehead;
  else throw hqd::InvalidInput("--solver must be fast or whitehead, got '" + solver + "'");
  const std::string c2f = a.get("coarse-to-fine", "auto");
  if (c2f == "auto") o.coarse_to_fine = true;
  else if (c2f == "subdivision") o.coarse_to_fine = true, o.coarse_intrinsic = false;
  else if (c2f == "off") o.coarse_to_fine = false;
  else throw hqd::InvalidInput("--coarse-to-fine must be auto, subdivision or off, got '" + c2f + "'");
  const std::string tri = a.get("triangulation", "auto");
  if (tri == "intrinsic") o.triangulation = hqd::Triangulation::IntrinsicDelaunay;
  else if (tri == "clamp") o.triangulation = hqd::Triangulation::Clamp;
  else if (tri == "auto") o.triangulation = hqd::Triangulation::Auto;
  else throw hqd::InvalidInput("--triangulation must be auto, intrinsic or clamp, got '" + tri + "'");
  run.quiet = a.has("quiet");
  run.tty = isatty(2);
  if (!run.quiet) {
    // At most five updates a second on a terminal (one line, redrawn), one every 5 s in a log;
    // the first one after that long, so a short run leaves no progress line in a log.
    auto last = std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
    const bool tty = run.tty;
    auto printed = run.progress_printed;
    o.diffusion.progress = [tty, last, printed](const hqd::Progress& p) {
      const auto now = std::chrono::steady_clock::now();
      if (now - *last < std::chrono::milliseconds(tty ? 200 : 5000)) return true;
      *last = now;
      *printed = true;
      std::fprintf(stderr, tty ? "\r%s %5.1f%%  moves %lld  energy %.10g   " : "%s %5.1f%%  moves %lld  energy %.10g\n",
                   p.stage.c_str(), 100.0 * p.fraction, p.moves, p.energy);
      return true;
    };
  }
  run.loaded = hqd::load_mesh(mesh_path);
  // --loops auto or auto:handles|tunnels|pants finds them; anything else is a loops file (also
  // one whose name starts with "auto").
  const std::string loops_arg = a.get("loops");
  if (loops_arg == "auto" || loops_arg.rfind("auto:", 0) == 0) {
    run.auto_loops.mode = hqd::parse_auto_loop_mode(loops_arg == "auto" ? "handles" : loops_arg.substr(5));
    run.automatic = true;
    if (find_auto) {
      auto found = hqd::automatic_loops_or_fewer(run.loaded.mesh, hqd::build_connectivity(run.loaded.mesh),
                                                 run.loaded.report.genus, run.auto_loops);
      run.loops = std::move(found.loops);
      run.shortfall = std::move(found.shortfall);
    }
  } else {
    run.loops = hqd::read_loops_file(loops_arg);
    if (run.loops.empty()) throw hqd::InvalidInput(loops_arg + " has no loops (--loops auto finds them)");
  }
  return run;
}

void print_summary(const FoliateRun& run, const hqd::FoliateResult& r) {
  // As the report: the singularities of the triangulation the diffusion ran on.
  const auto& s = r.intrinsic && !r.working.flips.empty() ? r.working_singularities : r.singularities;
  std::cout << "genus " << run.loaded.report.genus << ", " << run.loaded.report.vertices << " vertices, " << r.loops.size()
            << " loops, " << run.method << ": energy " << r.diffusion.energy << ", " << r.diffusion.moves << " moves, "
            << (r.diffusion.converged ? "converged" : "NOT converged") << ", " << s.zeros.size() << " zeros, "
            << s.poles.size() << " poles, index sum " << s.index_sum << ", " << r.seconds_total << " s\n";
}

int cmd_foliate(int argc, char** argv) {
  Args a = parse(argc, argv, kRunFlags, kFoliateOptions);
  check_outputs(a, {"report", "foliation-out"});
  const auto run = prepare_foliate(a, true);
  // Automatic loops get the pole relief, as in param (pipeline.h); a loops file keeps its weights.
  std::vector<hqd::Loop> loops = run.loops;
  auto result = run.automatic ? hqd::foliate_with_pole_relief(run.loaded.mesh, run.loaded.report, loops, run.options)
                              : hqd::foliate(run.loaded.mesh, run.loaded.report, loops, run.options);
  if (!run.shortfall.empty()) result.warnings.insert(result.warnings.begin(), run.shortfall);
  run.end_progress();
  auto report = hqd::foliate_report_json(run.loaded.mesh, run.loaded.report, result, run.method);
  report["ok"] = true;
  // The report last: it says the run worked only once every other output is written.
  if (a.has("foliation-out")) write_json(hqd::foliation_values_json(result), a.get("foliation-out"));
  if (a.has("report")) write_json(report, a.get("report"));
  g_report_written = a.has("report");
  print_summary(run, result);
  for (const auto& w : result.warnings) std::cerr << "warning: " << w << "\n";
  return 0;
}

int cmd_param(int argc, char** argv) {
  Args a = parse(argc, argv, kRunFlags, kParamOptions);
  if (!a.has("out")) throw hqd::InvalidInput("param needs --out OUT.obj");
  {
    std::string ext = std::filesystem::path(a.get("out")).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return std::tolower(ch); });
    if (ext != ".obj") throw hqd::InvalidInput("param writes an OBJ file: --out must end in .obj, got '" + a.get("out") + "'");
  }
  check_outputs(a, {"out", "report", "uv-svg"});
  hqd::ParameterizeOptions po;
  const std::string vm = a.get("v-method", "lsq");
  if (vm == "lsq") po.coords.v_method = hqd::VMethod::Lsq;
  else if (vm == "dual") po.coords.v_method = hqd::VMethod::Dual;
  else throw hqd::InvalidInput("--v-method must be lsq or dual, got '" + vm + "'");
  const std::string poles = a.get("poles", "cones");
  if (poles == "cones") po.poles = hqd::PolePolicy::Cones;
  else if (poles == "error") po.poles = hqd::PolePolicy::Error;
  else throw hqd::InvalidInput("--poles must be cones or error, got '" + poles + "'");
  const auto run = prepare_foliate(a, false);
  po.foliate = run.options;
  po.auto_loops = run.auto_loops;  // used when run.loops is empty (--loops auto)
  const auto r = hqd::parameterize(run.loaded.mesh, run.loaded.report, run.loops, po);
  run.end_progress();
  const auto& nc = r.coords;
  hqd::write_obj_with_uvs(a.get("out"), run.loaded.mesh, nc.corner_uv);
  if (a.has("uv-svg")) {
    hqd::SvgOptions so;
    so.seam_edges = nc.seam_edges;
    for (const auto& z : nc.zeros) so.zero_vertices.push_back(z.vertex);
    hqd::write_uv_svg(a.get("uv-svg"), r.foliation.conn, nc.corner_uv, so);
  }
  if (a.has("report")) {
    auto report = hqd::parameterize_report_json(run.loaded.mesh, r, po);
    report["ok"] = true;
    write_json(report, a.get("report"));
    g_report_written = true;
  }
  print_summary(run, r.foliation);
  const auto& m = nc.metrics;
  std::cout << "uv (" << vm << "): qc mean " << m.qc_mean << ", p95 " << m.qc_p95 << ", max " << m.qc_max << ", "
            << m.flipped_faces << " flipped, " << m.seam_edges << " seam edges, seam transition error "
            << m.seam_transition_error_max << "; wrote " << a.get("out") << "\n";
  for (const auto& w : r.warnings) std::cerr << "warning: " << w << "\n";
  return 0;
}

// Most of a run's first touches of new memory are page faults, one per 4 KiB page: about
// 32,000 on a 30k-vertex mesh and 390,000 at 300k, a tenth of the time of `param`.  Where the
// kernel backs large allocations with 2 MiB pages only when asked (THP mode "madvise"), glibc
// (2.35 and later) asks for them with its glibc.malloc.hugetlb tunable, which it reads at
// start-up only: so the command execs itself once with it set (the same arguments and binary;
// HQD_HUGE_PAGES_RESTARTED marks the second start, so there is no other).  The restart costs
// about 9 ms, so only loops, foliate and param make it.  Nothing is done where the mode is
// "always" or "never", outside glibc, under valgrind (its tools would not follow), when the
// binary was started through the dynamic loader, or where GLIBC_TUNABLES names the tunable
// already: GLIBC_TUNABLES=glibc.malloc.hugetlb=0 opts out (for a debugger, say, which would
// otherwise stop at the exec).  If the exec fails, the command runs as it is.
// (docs/benchmarks.md, "Huge pages for the command line")
#if defined(__linux__) && defined(__GLIBC__)
#if __GLIBC_PREREQ(2, 35)
#define HQD_RESTART_ON_HUGE_PAGES 1
#endif
#endif
void run_on_huge_pages(int argc, char** argv) {
#ifdef HQD_RESTART_ON_HUGE_PAGES
  if (argc < 2 || std::getenv("HQD_HUGE_PAGES_RESTARTED")) return;
  const std::string cmd = argv[1];
  if (cmd != "loops" && cmd != "foliate" && cmd != "param") return;
  const char* current = std::getenv("GLIBC_TUNABLES");
  if (current && std::strstr(current, "glibc.malloc.hugetlb")) return;
  const char* preload = std::getenv("LD_PRELOAD");
  if (preload && std::strstr(preload, "vgpreload")) return;
  {
    std::ifstream thp("/sys/kernel/mm/transparent_hugepage/enabled");  // closed before the exec
    std::string mode;
    if (!std::getline(thp, mode) || mode.find("[madvise]") == std::string::npos) return;
  }
  // The binary itself, not /proc/self/exe (the process name, for ps and pkill, comes from the
  // path exec'd): argv[0] where it names that file (a symlink keeps its name), else its target.
  char path[4096];
  const ssize_t n = readlink("/proc/self/exe", path, sizeof(path) - 1);
  if (n <= 0 || n >= static_cast<ssize_t>(sizeof(path)) - 1) return;
  path[n] = '\0';
  const char* base = std::strrchr(path, '/');
  base = base ? base + 1 : path;
  if (std::strncmp(base, "ld-", 3) == 0 || std::strncmp(base, "ld.so", 5) == 0) return;  // via the loader
  std::string target = path;
  if (argv[0] && std::strchr(argv[0], '/')) {
    char* resolved = realpath(argv[0], nullptr);
    if (resolved && target == resolved) target = argv[0];
    std::free(resolved);
  }
  const bool had = current != nullptr;
  const std::string before = had ? current : "";
  const std::string value = before.empty() ? "glibc.malloc.hugetlb=1" : before + ":glibc.malloc.hugetlb=1";
  if (setenv("GLIBC_TUNABLES", value.c_str(), 1) != 0 || setenv("HQD_HUGE_PAGES_RESTARTED", "1", 1) != 0) return;
  execv(target.c_str(), argv);
  if (had) setenv("GLIBC_TUNABLES", before.c_str(), 1);
  else unsetenv("GLIBC_TUNABLES");
  unsetenv("HQD_HUGE_PAGES_RESTARTED");
#else
  (void)argc, (void)argv;
#endif
}

}  // namespace

int main(int argc, char** argv) {
  run_on_huge_pages(argc, argv);
  if (argc < 2) {
    std::cerr << kUsage;
    return 2;
  }
  const std::string cmd = argv[1];
  omerr().disable();  // OpenMesh's readers and writers report through their own streams
  omlog().disable();
  omout().disable();
  // A failing foliate or param still writes its --report, so a batch finds what went wrong
  // beside the reports of the meshes that worked.
  const auto fail = [&](const char* kind, const std::string& message, int status) {
    std::cerr << "error: " << (std::string(kind) == "internal" ? "internal: " : "") << message << "\n";
    if (cmd == "foliate" || cmd == "param") write_failure_report(argc, argv, kind, message, status);
    return status;
  };
  const std::string help = command_help(cmd);
  for (int i = 2; i < argc && !help.empty(); ++i) {
    if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") {
      std::cout << help;
      return 0;
    }
  }
  try {
    if (cmd == "info") return cmd_info(argc, argv);
    if (cmd == "generate") return cmd_generate(argc, argv);
    if (cmd == "loops") return cmd_loops(argc, argv);
    if (cmd == "foliate") return cmd_foliate(argc, argv);
    if (cmd == "param") return cmd_param(argc, argv);
    if (cmd == "--help" || cmd == "-h" || cmd == "help") {
      std::cout << kUsage;
      return 0;
    }
    std::cerr << "error: unknown command '" << cmd << "' (commands: info, generate, loops, foliate, param; see hqd --help)\n";
    return 2;
  } catch (const hqd::InvalidInput& e) {
    return fail("invalid_input", e.what(), 2);
  } catch (const hqd::TopologyError& e) {
    return fail("topology", e.what(), 2);
  } catch (const hqd::SolverError& e) {
    return fail("solver", e.what(), 1);
  } catch (const hqd::Cancelled& e) {
    return fail("cancelled", e.what(), 1);
  } catch (const std::exception& e) {
    return fail("internal", e.what(), 1);
  }
}
