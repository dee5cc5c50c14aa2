#pragma once
// Shared harness of the libFuzzer targets: every reader takes a path (it is bounded by the file's
// real size), so each input is written to a file in a per-process scratch folder (on /dev/shm when
// there is one, or $QUADPARAM_FUZZ_SCRATCH) and read back through the public entry point. A reader may only ever throw
// quadparam::InputError for bad bytes; any other exception escaping it is a finding (abort).
#include "quadparam/mesh/load.h"
#include "quadparam/mesh/types.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

namespace qpfuzz {

//! The scratch folder of this process, created on first use. It also holds a small fixed binary
//! file "b.bin" (bytes 0..255 repeated, 4 KiB) and "t.png" (a 2x2 PNG), so glTF / OBJ inputs that
//! name them reach the buffer / image code paths.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    namespace fs = std::filesystem;
    std::error_code ec;
    // tools/run_fuzz.sh points QUADPARAM_FUZZ_SCRATCH at a folder it removes afterwards.
    const char* env = std::getenv("QUADPARAM_FUZZ_SCRATCH");
    fs::path base = env && *env ? fs::path(env)
                    : fs::is_directory("/dev/shm", ec) ? fs::path("/dev/shm")
                                                       : fs::temp_directory_path();
    fs::path d = base / ("quadparam-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(d / "sub", ec);
    {
      std::ofstream b(d / "b.bin", std::ios::binary);
      for (int i = 0; i < 4096; ++i) b.put(static_cast<char>(i & 255));
    }
    {
      // 2x2 RGB PNG (valid: CRCs and zlib stream checked).
      static const unsigned char png[] = {
          0x89, 0x50, 0x4E, 0x47, 0x0D, 0x0A, 0x1A, 0x0A, 0x00, 0x00, 0x00, 0x0D, 0x49, 0x48, 0x44, 0x52,
          0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x02, 0x08, 0x02, 0x00, 0x00, 0x00, 0xFD, 0xD4, 0x9A,
          0x73, 0x00, 0x00, 0x00, 0x11, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9C, 0x63, 0xF8, 0xCF, 0xC0, 0xC0,
          0xF0, 0x1F, 0x8C, 0x80, 0x18, 0x00, 0x1D, 0xF0, 0x03, 0xFD, 0xD3, 0xD0, 0x7D, 0x26, 0x00, 0x00,
          0x00, 0x00, 0x49, 0x45, 0x4E, 0x44, 0xAE, 0x42, 0x60, 0x82};
      std::ofstream p(d / "t.png", std::ios::binary);
      p.write(reinterpret_cast<const char*>(png), sizeof(png));
    }
    std::atexit([] {
      std::error_code e;
      std::filesystem::remove_all(scratch_dir(), e);
    });
    return d;
  }();
  return dir;
}

//! Writes the fuzz input to scratch_dir()/name and returns its path.
inline std::string write_input(const std::uint8_t* data, std::size_t size, const std::string& name) {
  const std::filesystem::path p = scratch_dir() / name;
  std::FILE* f = std::fopen(p.c_str(), "wb");
  if (!f) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  return p.string();
}

[[noreturn]] inline void finding(const char* what, const char* detail) {
  std::fprintf(stderr, "FUZZ FINDING: %s: %s\n", what, detail);
  std::fflush(stderr);
  std::abort();
}

//! Checks the invariants every loaded mesh must satisfy (indices in range, finite positions,
//! attribute arrays empty or of the right size). A violation is a finding.
inline void check_mesh(const quadparam::TriangleMesh& m) {
  const auto nv = static_cast<long long>(m.positions.size());
  for (const auto& p : m.positions)
    if (!p.allFinite()) finding("loaded mesh", "non-finite position");
  for (const auto& t : m.triangles)
    for (int v : t)
      if (v < 0 || v >= nv) finding("loaded mesh", "triangle index out of range");
  if (!m.colors.empty() && m.colors.size() != m.positions.size()) finding("loaded mesh", "colors size");
  if (!m.corner_uvs.empty() && m.corner_uvs.size() != m.triangles.size()) finding("loaded mesh", "corner_uvs size");
  if (!m.triangle_texture.empty() && m.triangle_texture.size() != m.triangles.size())
    finding("loaded mesh", "triangle_texture size");
  for (int t : m.triangle_texture)
    if (t < -1 || t >= static_cast<long long>(std::max(m.textures.size(), m.texture_fallback_color.size())))
      finding("loaded mesh", "triangle_texture index out of range");
  for (const auto& img : m.textures)
    if (!img.empty() && img.rgba.size() != static_cast<std::size_t>(img.width) * img.height * 4)
      finding("loaded mesh", "image size");
  for (int v : m.file_vertex_to_vertex)
    if (v < -1 || v >= nv) finding("loaded mesh", "file_vertex_to_vertex out of range");
}

//! Loads the file through load_mesh; InputError is the expected outcome for bad bytes.
inline void load_and_check(const std::string& path) {
  try {
    quadparam::LoadOptions options;
    const quadparam::LoadResult r = quadparam::load_mesh(path, options);
    check_mesh(r.mesh);
  } catch (const quadparam::InputError&) {
  } catch (const std::exception& e) {
    finding("exception other than InputError", e.what());
  }
}

} // namespace qpfuzz
