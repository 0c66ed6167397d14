#include <gtest/gtest.h>

#include "mvtf/core/error.hpp"
#include "mvtf/core/grid.hpp"

using namespace mvtf;

namespace {
struct Budget {
  explicit Budget(std::uint64_t bytes) { set_memory_budget(bytes); }
  ~Budget() { set_memory_budget(0); }
};
}  // namespace

TEST(MemoryBudget, CountsTheStoredBytesAndTheFloatCopy) {
  const Budget budget(1 << 20);
  // 64³ uint8: 256 KiB stored fits alone; with its float32 copy (1 MiB more) it does not.
  EXPECT_EQ(checked_byte_count({64, 64, 64}, 1, 1, "v.nii", "dim"), 262144u);
  try {
    (void)checked_byte_count({64, 64, 64}, 1, 1, "v.nii", "dim", sizeof(float));
    FAIL() << "accepted";
  } catch (const FormatError& e) {
    EXPECT_EQ(e.message(),
              "volume needs 1310720 bytes as read (262144 stored + 1048576 as float32), more than the memory budget "
              "of 1048576 (--max-memory, MVTF_MAX_MEMORY; default half the RAM)");
    EXPECT_EQ(e.file(), "v.nii");
    EXPECT_EQ(e.field(), "dim");
  }
  EXPECT_EQ(checked_byte_count({32, 32, 32}, 2, 2, {}, "dim", sizeof(float)), 131072u);
  EXPECT_THROW((void)checked_byte_count({1 << 30, 1 << 30, 1 << 30}, 1, 1, {}, "dim"), FormatError);
}

TEST(MemoryBudget, DefaultIsHalfTheRamAndZeroRestoresIt) {
  const std::uint64_t fallback = memory_budget();
  EXPECT_GT(fallback, 256u << 20);
  set_memory_budget(12345);
  EXPECT_EQ(memory_budget(), 12345u);
  set_memory_budget(0);
  EXPECT_EQ(memory_budget(), fallback);
}
