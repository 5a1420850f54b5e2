#pragma once

// What the structured fuzz targets share: typed values read off the fuzzer's bytes, and the
// abort that tells libFuzzer (and the regression tests) a property broke.

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

namespace robosync::fuzz {

[[noreturn]] inline void sample_property_broken(const char* what) {
  std::fprintf(stderr, "fuzz property broken: %s\n", what);
  std::abort();
}

/// Reads typed values off the fuzzer's bytes; zeros once they run out.
class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : p_(data), end_(data + size) {}
  [[nodiscard]] bool empty() const { return p_ >= end_; }
  [[nodiscard]] std::size_t left() const { return empty() ? 0 : static_cast<std::size_t>(end_ - p_); }
  std::uint8_t u8() { return empty() ? 0 : *p_++; }
  template <class T>
  T raw() {
    T v{};
    std::uint8_t buf[sizeof(T)] = {};
    for (auto& b : buf) b = u8();
    std::memcpy(&v, buf, sizeof(T));
    return v;
  }
  /// A double, mostly from a small set of ordinary and hostile values (NaN, ±Inf, 1e300,
  /// denormals), else a small multiple of 0.05, else raw bits.
  double value() {
    static constexpr double kSpecial[] = {0.0, 0.1, -0.3, 1.0, std::numeric_limits<double>::quiet_NaN(),
                                          std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                                          1e300, -1e300, std::numeric_limits<double>::denorm_min(),
                                          std::numeric_limits<double>::max(), 999.0, 1001.0};
    const std::uint8_t k = u8();
    if (k < sizeof(kSpecial) / sizeof(double)) return kSpecial[k];
    if (k < 200) return (static_cast<double>(k) - 100.0) * 0.05;
    return raw<double>();
  }
  /// The rest of the bytes as a string.
  std::string rest() {
    std::string s(reinterpret_cast<const char*>(p_), left());
    p_ = end_;
    return s;
  }

 private:
  const std::uint8_t* p_;
  const std::uint8_t* end_;
};

}  // namespace robosync::fuzz
