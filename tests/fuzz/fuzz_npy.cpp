// npy: parse, then every accessor a reader of a recording may call on what parse returns.
#include "fuzz_support.h"
#include "io/npy.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hocap;
  return fuzz::expectFormatError([&] {
    const io::NpyArray a = io::parseNpy(fuzz::asBytes(data, size), "fuzz.npy");
    (void)a.shapeString();
    (void)a.dtypeString();
    if (a.dtype == io::DType::Unicode) (void)a.strings();
    else (void)a.asDoubles();
    if (a.dtype == io::DType::Float32) (void)a.values<float>();
    if (a.dtype == io::DType::Int64) (void)a.values<std::int64_t>();
    if (a.dtype == io::DType::UInt8) (void)a.values<std::uint8_t>();
    // What Studio writes back must parse to the same array.
    const auto again = io::parseNpy(io::serializeNpy(a), "fuzz.npy (rewritten)");
    if (again.data != a.data || again.shape != a.shape) __builtin_trap();
  });
}
