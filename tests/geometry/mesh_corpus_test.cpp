// Real files other tools wrote: Debian's assimp-testmodels (Blender, 3ds Max, VCGLIB, the glTF
// sample models, ...). Every file of a format stewie reads goes through assimp alone and through
// stewie's reader, each in a child process with a time and a memory bound:
//  - where assimp reads triangles, stewie reads the same parts, triangles and vertices, or
//    refuses it for one of the reasons listed below (which must still hold);
//  - where assimp reads none (an error, a crash, points or lines only), stewie refuses it;
//  - every refusal names the file; nothing crashes or hangs.
#include <gtest/gtest.h>

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "geometry/cad_import.h"

namespace stewie::geometry {
namespace {
namespace fs = std::filesystem;

const fs::path kCorpus = "/usr/share/assimp/models";
// The formats read_mesh_file is documented to read (docs/geometry.md).
const char* const kExtensions[] = {".stl", ".obj", ".ply", ".off", ".gltf", ".glb", ".3mf"};
// A child taking longer than this hangs (the largest file, 2.2 MB, takes well under a second).
constexpr int kTimeoutMs = 20000;
// And more memory than this is a finding too (an allocation past it fails in the child).
constexpr rlim_t kMemoryBytes = rlim_t(4) << 30;

// What one reader made of one file.
struct Outcome {
  enum Kind { kRead, kRefused, kCrashed, kHung } kind = kCrashed;
  long parts = 0, triangles = 0, vertices = 0;  // when read
  std::string text;                              // the error, or how it died
};

// A forked child writing one line ("ok P T V" or "error MESSAGE") to a pipe.
struct Child {
  pid_t pid = -1;
  int fd = -1;
  std::chrono::steady_clock::time_point deadline;
};

// Starts `work` in a child; assimp's and stewie's children run at once (two cores).
template <typename F>
Child start_child(F work) {
  int fd[2];
  if (pipe(fd) != 0) return {};
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    // At most 4 GB of memory: assimp asks for 16 GB on the corpus's invalid/OutOfMemory.off.
    const rlimit memory{kMemoryBytes, kMemoryBytes};
    setrlimit(RLIMIT_AS, &memory);
    std::string line;
    try {
      line = work();
    } catch (const std::exception& e) {
      line = std::string("error ") + e.what();
    }
    for (char& c : line)
      if (c == '\n') c = ' ';
    line += '\n';
    for (std::size_t at = 0; at < line.size();) {
      const ssize_t n = write(fd[1], line.data() + at, line.size() - at);
      if (n <= 0) break;
      at += static_cast<std::size_t>(n);
    }
    _exit(0);
  }
  close(fd[1]);
  return {pid, fd[0], std::chrono::steady_clock::now() + std::chrono::milliseconds(kTimeoutMs)};
}

// Its answer, or how it died; a child past its deadline is killed.
Outcome finish_child(const Child& c) {
  if (c.pid < 0) return {Outcome::kCrashed, 0, 0, 0, "pipe or fork failed"};
  std::string got;
  bool hung = false;
  for (;;) {
    // What it has written counts even when the deadline passed while another child was awaited.
    const long left = std::max<long>(
        0, std::chrono::duration_cast<std::chrono::milliseconds>(c.deadline - std::chrono::steady_clock::now()).count());
    pollfd p{c.fd, POLLIN, 0};
    const int r = poll(&p, 1, static_cast<int>(left));
    if (r == 0 && left == 0) {
      hung = true;
      break;
    }
    if (r <= 0) continue;  // interrupted
    char buf[4096];
    const ssize_t n = read(c.fd, buf, sizeof buf);
    if (n <= 0) break;
    got.append(buf, static_cast<std::size_t>(n));
  }
  close(c.fd);
  if (hung) kill(c.pid, SIGKILL);
  int status = 0;
  waitpid(c.pid, &status, 0);
  Outcome o;
  if (hung) return {Outcome::kHung, 0, 0, 0, fmt::format("no answer within {} s", kTimeoutMs / 1000)};
  if (WIFSIGNALED(status)) return {Outcome::kCrashed, 0, 0, 0, fmt::format("killed by signal {}", WTERMSIG(status))};
  if (!got.empty() && got.back() == '\n') got.pop_back();
  if (got.rfind("ok ", 0) == 0) {
    std::istringstream in(got.substr(3));
    o.kind = Outcome::kRead;
    in >> o.parts >> o.triangles >> o.vertices;
    return o;
  }
  if (got.rfind("error ", 0) == 0) return {Outcome::kRefused, 0, 0, 0, got.substr(6)};
  return {Outcome::kCrashed, 0, 0, 0, "exited without an answer"};
}

// assimp alone, with stewie's flags. Counted as stewie counts: one part per placement of a mesh
// that has triangles, its triangles, and all its vertices as assimp gives them (before stewie
// merges corners at the same position).
std::string read_with_assimp(const std::string& path) {
  Assimp::Importer importer;
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_ValidateDataStructure);
  if (!scene || !scene->mRootNode || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE)) {
    return std::string("error ") + importer.GetErrorString();
  }
  long parts = 0, triangles = 0, vertices = 0;
  std::vector<const aiNode*> stack{scene->mRootNode};
  while (!stack.empty()) {
    const aiNode* node = stack.back();
    stack.pop_back();
    for (unsigned k = 0; k < node->mNumMeshes; ++k) {
      const aiMesh* m = scene->mMeshes[node->mMeshes[k]];
      long t = 0;
      for (unsigned f = 0; f < m->mNumFaces; ++f) t += m->mFaces[f].mNumIndices == 3 ? 1 : 0;
      if (t == 0) continue;
      ++parts;
      triangles += t;
      vertices += m->mNumVertices;
    }
    for (unsigned c = 0; c < node->mNumChildren; ++c) stack.push_back(node->mChildren[c]);
  }
  return fmt::format("ok {} {} {}", parts, triangles, vertices);
}

std::string read_with_stewie(const std::string& path) {
  const CadFile f = read_mesh_file(path, LengthUnit::kMillimetre);
  long triangles = 0, vertices = 0;
  for (const auto& p : f.parts) {
    triangles += static_cast<long>(p.mesh.triangles.size());
    vertices += static_cast<long>(p.mesh.vertices.size()) + p.merged_vertices;
  }
  return fmt::format("ok {} {} {}", f.parts.size(), triangles, vertices);
}

// The files assimp reads with triangles that stewie refuses, each for a reason of its own
// (docs/geometry.md): the path under the corpus, and a part of the message.
const std::map<std::string, std::string> kRefusedOnPurpose = {
    // glTF2 accessor bounds of +-inf and vertices to match: not a finite point
    {"glTF2/BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb", "is (-inf, -0.5, 0.5) m: its x coordinate is infinite"},
    // a face of 0 corners first, which assimp skips (and then its two passes over the faces
    // disagree: SEGV in a fuzz finding), then a face line with its corner count and none of its
    // indices, which assimp reads on past (out of its buffer in another finding)
    {"OFF/invalid.off", "face 1 of the OFF file (line 4 after the header) has 0 corners: expected 1 to 9"},
};

const char* kind_name(Outcome::Kind k) {
  switch (k) {
    case Outcome::kRead: return "read";
    case Outcome::kRefused: return "refused";
    case Outcome::kCrashed: return "crashed";
    case Outcome::kHung: return "hung";
  }
  return "?";
}

TEST(MeshCorpus, EveryFileAssimpReadsStewieReadsWithTheSameCountsOrRefusesByName) {
  if (!fs::is_directory(kCorpus)) GTEST_SKIP() << kCorpus << " is missing: install assimp-testmodels (./stewie does)";
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(kCorpus)) {
    if (!entry.is_regular_file()) continue;
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (std::find(std::begin(kExtensions), std::end(kExtensions), ext) != std::end(kExtensions)) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_GT(files.size(), 90u) << "the corpus has about 100 files of these formats";
  const auto t0 = std::chrono::steady_clock::now();
  int assimp_read = 0, assimp_triangles = 0, equal = 0, refused = 0, refused_no_triangles = 0;
  std::map<std::string, int> refusals_seen;
  for (const auto& file : files) {
    const std::string path = file.string();
    const std::string rel = fs::relative(file, kCorpus).string();
    const Child assimp_child = start_child([&] { return read_with_assimp(path); });
    const Child stewie_child = start_child([&] { return read_with_stewie(path); });
    const Outcome a = finish_child(assimp_child);
    const Outcome s = finish_child(stewie_child);
    SCOPED_TRACE(rel + ": assimp " + kind_name(a.kind) + " " + a.text + ", stewie " + kind_name(s.kind) + " " + s.text);
    // Nothing crashes or hangs in stewie; a refusal names the file.
    ASSERT_TRUE(s.kind == Outcome::kRead || s.kind == Outcome::kRefused);
    if (s.kind == Outcome::kRefused) {
      ++refused;
      EXPECT_NE(s.text.find(path), std::string::npos) << "the message does not name the file";
    }
    if (a.kind == Outcome::kRead) ++assimp_read;
    const bool assimp_has_triangles = a.kind == Outcome::kRead && a.triangles > 0;
    if (assimp_has_triangles) ++assimp_triangles;
    const auto on_purpose = kRefusedOnPurpose.find(rel);
    if (on_purpose != kRefusedOnPurpose.end()) {
      EXPECT_TRUE(assimp_has_triangles) << "listed as refused on purpose, but assimp does not read it";
      ASSERT_EQ(s.kind, Outcome::kRefused) << "listed as refused on purpose, but stewie reads it";
      EXPECT_NE(s.text.find(on_purpose->second), std::string::npos) << "expected the reason: " << on_purpose->second;
      ++refusals_seen[rel];
      continue;
    }
    if (assimp_has_triangles) {
      ASSERT_EQ(s.kind, Outcome::kRead) << "assimp reads it, stewie refuses it";
      EXPECT_EQ(s.parts, a.parts);
      EXPECT_EQ(s.triangles, a.triangles);
      EXPECT_EQ(s.vertices, a.vertices);
      if (s.parts == a.parts && s.triangles == a.triangles && s.vertices == a.vertices) ++equal;
    } else {
      // assimp fails, crashes or reads no triangles: stewie refuses it.
      EXPECT_EQ(s.kind, Outcome::kRefused) << "stewie reads what assimp does not";
      if (a.kind == Outcome::kRead) {
        EXPECT_NE(s.text.find("holds no triangles"), std::string::npos);
        ++refused_no_triangles;
      }
    }
  }
  for (const auto& [rel, reason] : kRefusedOnPurpose) EXPECT_EQ(refusals_seen[rel], 1) << rel << " is not in the corpus";
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("corpus: %zu files (%s); assimp read %d (%d with triangles); stewie read %d with the same counts, refused %d "
              "(%d with no triangles, %zu on purpose, %d that assimp cannot read either), in %.1f s\n",
              files.size(), kCorpus.c_str(), assimp_read, assimp_triangles, equal, refused, refused_no_triangles,
              kRefusedOnPurpose.size(), refused - refused_no_triangles - static_cast<int>(kRefusedOnPurpose.size()), seconds);
}

}  // namespace
}  // namespace stewie::geometry
