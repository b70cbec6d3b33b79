// LargePageAllocator: small blocks from operator new, large ones 2 MiB-aligned and in huge
// pages where the kernel offers them, a freed large block reused by the thread's next one, and
// a run's rows in such a block.
#include "legsync/sim/large_page_allocator.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cstdint>
#include <fstream>
#include <numeric>
#include <string>
#include <vector>

#include "legsync/io/scenario_reader.hpp"
#include "legsync/sim/simulate.hpp"

namespace legsync {
namespace {

using Doubles = std::vector<double, LargePageAllocator<double>>;
constexpr std::size_t kHugePage = memory_detail::kHugePageBytes;

bool huge_page_aligned(const void* p) { return reinterpret_cast<std::uintptr_t>(p) % kHugePage == 0; }

long minor_page_faults() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_minflt;
}

/// Whether this kernel gives transparent huge pages to memory that asks (sysfs "[always]" or
/// "[madvise]").
bool transparent_huge_pages_on_advice() {
  std::ifstream file("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string setting;
  std::getline(file, setting);
  return setting.find("[always]") != std::string::npos || setting.find("[madvise]") != std::string::npos;
}

TEST(LargePageAllocator, KeepsTheValuesOfSmallAndLargeVectorsAsTheyGrow) {
  Doubles values;
  for (int i = 0; i < 1'000'000; ++i) values.push_back(0.5 * i);  // 8 MB: small, then large blocks
  EXPECT_TRUE(huge_page_aligned(values.data()));
  for (int i = 0; i < 1'000'000; i += 9973) ASSERT_EQ(values[static_cast<std::size_t>(i)], 0.5 * i);
  const Doubles copy = values;
  EXPECT_EQ(copy, values);
  Doubles small(100, 2.0);
  EXPECT_EQ(std::accumulate(small.begin(), small.end(), 0.0), 200.0);
}

TEST(LargePageAllocator, TheThreadsNextLargeBlockIsTheOneItFreed) {
  // Freed and asked again (the next run of a sweep or a benchmark): the same memory, whose
  // pages are already there.
  const void* first = nullptr;
  {
    Doubles values(kHugePage);  // 16 MiB
    first = values.data();
  }
  Doubles again(kHugePage / 2);
  EXPECT_EQ(again.data(), first);
  Doubles other(kHugePage / 2);  // the kept block is taken: a new one
  EXPECT_NE(other.data(), first);
  EXPECT_TRUE(huge_page_aligned(other.data()));
}

TEST(LargePageAllocator, FillingALargeBlockTakesAFewFaultsNotOneA4KiBPage) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer's shadow memory has page faults of its own";
#endif
  if (!transparent_huge_pages_on_advice()) GTEST_SKIP() << "transparent huge pages are off here";
  // 34 MiB, more than any block a test before may have left for reuse: in 4 KiB pages 8704
  // faults, in 2 MiB pages 17.
  const long before = minor_page_faults();
  const Doubles values((std::size_t{34} << 20) / sizeof(double), 1.0);
  const long faults = minor_page_faults() - before;
  EXPECT_LT(faults, 500) << "filling " << values.size() * sizeof(double) << " bytes";
}

TEST(LargePageAllocator, APaperRunsRowsAreInOneLargeBlock) {
  const SimulationResult run = simulate(paper_scenario());
  ASSERT_EQ(run.rows.size(), 15001u);
  EXPECT_GE(run.rows.size() * sizeof(OutputRow), kHugePage);
  EXPECT_TRUE(huge_page_aligned(run.rows.data()));
}

}  // namespace
}  // namespace legsync
