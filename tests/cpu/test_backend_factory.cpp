/// @file test_backend_factory.cpp
/// Backends by name and `auto`'s choice (cpu/backend_factory.cpp): what each name creates, and that `auto`
/// falls back to `cpu` without a usable GPU and otherwise picks by the body's size.

#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "core/compliance_backend.hpp"
#include "core/errors.hpp"
#include "core/gpu_backends.hpp"

namespace softinv {
namespace backend_factory_test {
namespace {

TEST(BackendFactory, NamesRoundTripAndUnknownNamesAreRejected) {
  for (const char* name :
       {"cpu-ref", "cpu", "gpu-sparse", "gpu-dense", "gpu-cudss", "gpu-multifrontal", "auto"})
    EXPECT_EQ(backend_kind_name(parse_backend_kind(name)), name);
  try {
    (void)parse_backend_kind("gpu");
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("gpu-dense"), std::string::npos) << e.what();  // lists the valid names
  }
  EXPECT_EQ(make_backend(BackendKind::CpuRef)->name(), "cpu-ref");
  EXPECT_EQ(make_backend(BackendKind::Cpu)->name(), "cpu");
}

TEST(BackendFactory, AutoPicksCpuWithoutGpuElseByBodySize) {
  std::string why;
  if (!gpu::device_available(&why)) {
    for (const Index dofs : {Index{0}, Index{3000}, Index{60000}})
      EXPECT_EQ(make_backend(BackendKind::Auto, dofs)->name(), "cpu") << dofs << " DoFs, " << why;
    return;
  }
  if (gpu::cudss_compiled()) {
    EXPECT_EQ(auto_multifrontal_max_dofs(), 8000);
    EXPECT_EQ(make_backend(BackendKind::Auto, 3000)->name(), "gpu-multifrontal");  // the trunk's or the cup's size
    EXPECT_EQ(make_backend(BackendKind::Auto, 8000)->name(), "gpu-multifrontal");  // the threshold itself
    EXPECT_EQ(make_backend(BackendKind::Auto, 8001)->name(), "gpu-cudss");
    EXPECT_EQ(make_backend(BackendKind::Auto, 60000)->name(), "gpu-cudss");
  } else {
    EXPECT_EQ(auto_multifrontal_max_dofs(), std::numeric_limits<Index>::max());
    for (const Index dofs : {Index{3000}, Index{60000}})
      EXPECT_EQ(make_backend(BackendKind::Auto, dofs)->name(), "gpu-multifrontal") << dofs << " DoFs";
  }
}

}  // namespace
}  // namespace backend_factory_test
}  // namespace softinv
