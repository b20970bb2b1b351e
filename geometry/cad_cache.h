#pragma once
// A STEP file's tessellation, kept on disk between runs. Tessellating the reference assembly at
// its 1 um chordal tolerance takes OpenCASCADE about 3 s, every time a robot that names it is
// loaded (each `stewie run`, each test process). The parts read (meshes, exact B-rep mass
// properties, units) are stored under a key that hashes everything they depend on:
//   - the file's bytes,
//   - the tessellation tolerances,
//   - the running executable's bytes (so a rebuilt reader never serves an old answer).
// An entry is written to a temporary name and renamed, so concurrent processes never read half
// of one; one that cannot be read is ignored and recomputed. Nothing is cached for meshes
// (assimp reads them in milliseconds).
//
// Where: $STEWIE_CACHE_DIR, else $XDG_CACHE_HOME/stewie/cad, else $HOME/.cache/stewie/cad.
// STEWIE_CACHE_DIR=off turns it off. The newest 64 entries are kept.

#include <string>

#include "geometry/cad_import.h"

namespace stewie::geometry {

/// read_cad(), with a STEP file's parts taken from the cache when an entry for exactly this file,
/// these tolerances and this executable exists, and stored there otherwise. Throws CadError as
/// read_cad() does (errors are never cached).
CadFile read_cad_cached(const std::string& path, LengthUnit units_if_unstated, const Tessellation& tol = {});

/// This process's reads served from the cache and tessellated (and stored) instead.
struct CadCacheCounts {
  long hits = 0, misses = 0;
};
CadCacheCounts cad_cache_counts();

/// The folder in use, or "" when caching is off or no folder can be made.
std::string cad_cache_dir();

}  // namespace stewie::geometry
