// `softinv paper`'s tables (robots/paper_tables.hpp): a backend that throws is listed as a failure and the
// other runs go on.

#include <gtest/gtest.h>

#include <string>

#include "core/gpu_backends.hpp"
#include "robots/paper_tables.hpp"

namespace softinv::robots {
namespace paper_tables_test {
namespace {

TEST(PaperTables, ABackendThatThrowsIsListedAndTheOtherRunsGoOn) {
  std::string why;
  if (gpu::device_available(&why)) GTEST_SKIP() << "a GPU is present: gpu-dense would run, not throw";
  PaperRunOptions options;
  options.backends = {BackendKind::GpuDense,
                      BackendKind::Cpu};  // gpu-dense first: its throw must not end the loop
  options.steps = 2;
  options.progress = false;
  const nlohmann::json tables = run_paper(options);
  const auto rows = paper_table2().size();
  ASSERT_EQ(tables["failures"].size(), rows);
  for (const auto& f : tables["failures"]) {
    EXPECT_EQ(f["backend"], "gpu-dense");
    EXPECT_FALSE(f["error"].get<std::string>().empty());
  }
  ASSERT_EQ(tables["table2"].size(), rows);  // every robot on cpu
  for (const auto& r : tables["table2"]) {
    EXPECT_EQ(r["backend"], "cpu");
    EXPECT_EQ(r["steps"], 2);
  }
}

}  // namespace
}  // namespace paper_tables_test
}  // namespace softinv::robots
