#pragma once
// Neighbour search: a cell grid plus a Verlet skin. The contact list holds every pair within
// r_i + r_j + skin at the last rebuild plus every pair ever bonded (intact or broken) at any
// gap: an intact bond acts at any gap, and a broken one stays on record (one list entry,
// evaluated each step, until a disc is removed) so that a pair that broke, separated and
// touches again is still known as broken (bond_contacts() never heals it unless asked). The
// list is rebuilt only when some disc (or wall) has moved more than half the skin; a rebuild
// merges the new pair list with the old one, so shear-force history, bond states and
// cohesions carry over. Cells of side 2 r_max + skin whatever the spread of the discs, stored
// densely while the bounding box spans at most 2 n + 16 of them and sparsely (occupied cells
// only) beyond: a rebuild takes O(n) time and memory even with debris far away. Every few
// rebuilds the discs are re-sorted by cell (one permutation of the disc arrays and contacts).
#include <cstdint>
#include <vector>

#include "demla/dem/scene.hpp"
#include "demla/dem/state.hpp"

namespace demla::dem {

enum class Resort : std::uint8_t {
  when_due = 0,  // every scene.neighbour.resort_every_rebuilds rebuilds
  never = 1,
  now = 2,       // re-sort in this rebuild
};

// What one rebuild's cell grid cost (read-out for tests and benchmarks; no effect on results).
struct RebuildStats {
  double cell_size_m = 0.0;        // side of the grid's square cells, m
  std::uint64_t grid_cells = 0;    // cells the grid stored: dense all, sparse the occupied ones
  std::uint64_t sort_buckets = 0;  // counting buckets of one pass of its sort by cell (memory
                                   // of the grid: O(grid_cells + sort_buckets + n))
  std::uint64_t pairs_tested = 0;  // (i, j) distance tests over all rows (its work)
};

// Rebuilds the contact list, the disc-wall candidates, the row offsets and the skin
// references from the current positions (see the header comment). Deterministic: the result
// does not depend on the thread count.
RebuildStats rebuild_neighbours(const Scene& scene, State& state, Resort resort = Resort::when_due);

// True when the skin test asks for a rebuild (a disc moved more than skin / 2 since the
// last rebuild, or disc plus wall displacement more than the skin, or a protocol asked).
bool needs_rebuild(const State& state);

// Rebuilds ContactStore::row_start from i.
void rebuild_adjacency(State& state);

// Reorders the discs: new index k holds the disc that had index new_to_old[k] (a
// permutation of [0, n)). Contacts and disc-wall candidates are remapped and re-sorted so
// that the ContactStore invariant (i < j, sorted by (i, j)) holds; histories are kept.
void permute_particles(State& state, const std::vector<std::uint32_t>& new_to_old);

}  // namespace demla::dem
