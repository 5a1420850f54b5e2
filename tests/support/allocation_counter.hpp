#pragma once

// Counts every heap allocation of the executable it is linked into (operator new and, since
// Eigen allocates with std::malloc, malloc/calloc/realloc too). Link allocation_counter.cpp into
// a test executable of its own: it replaces the global allocation functions.

namespace robosync::testing {

/// Allocations so far in this process.
[[nodiscard]] long allocation_count() noexcept;

}  // namespace robosync::testing
