// libFuzzer target: design.json as rolypoly verify reads it (verify::parse_design_record).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "fuzz/fuzz_entries.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const std::string broken = rolypoly::fuzz::run_design_record(bytes);
  if (!broken.empty()) {
    std::fprintf(stderr, "fuzz_design_record: %s\n", broken.c_str());
    std::abort();
  }
  return 0;
}
