// Bit-exact DBC signal codec (Intel and Motorola byte order) and multiplexed message decoding.
#include "vcalib/drivers/can/dbc_codec.h"

#include <cmath>
#include <cstring>
#include <limits>

namespace vcalib {

namespace {

uint64_t lowMask(uint32_t n) {
  return n >= 64 ? ~uint64_t{0} : (uint64_t{1} << n) - 1;
}

bool checkLength(const DbcSignal& s, size_t len, std::string* why) {
  size_t need = signalBytesNeeded(s);
  if (len >= need) return true;
  if (why)
    *why = "signal " + s.name + " needs " + std::to_string(need) + " bytes, the frame has " +
           std::to_string(len);
  return false;
}

}  // namespace

size_t signalBytesNeeded(const DbcSignal& s) {
  if (s.little_endian) return (s.start_bit + s.length - 1) / 8 + 1;
  size_t first_byte = s.start_bit / 8;
  size_t in_first = s.start_bit % 8 + 1;
  if (s.length <= in_first) return first_byte + 1;
  return first_byte + 1 + (s.length - in_first + 7) / 8;
}

bool extractRaw(const DbcSignal& s, const uint8_t* data, size_t len, uint64_t* raw,
                std::string* why) {
  if (!checkLength(s, len, why)) return false;
  uint64_t v = 0;
  if (s.little_endian) {
    uint32_t done = 0, bit = s.start_bit;
    while (done < s.length) {
      uint32_t off = bit % 8, n = std::min(8 - off, s.length - done);
      uint64_t piece = (data[bit / 8] >> off) & lowMask(n);
      v |= piece << done;
      done += n;
      bit += n;
    }
  } else {
    uint32_t left = s.length, byte = s.start_bit / 8, top = s.start_bit % 8;
    while (left > 0) {
      uint32_t n = std::min(top + 1, left);
      uint64_t piece = (data[byte] >> (top + 1 - n)) & lowMask(n);
      v = (n >= 64 ? 0 : v << n) | piece;
      left -= n;
      ++byte;
      top = 7;
    }
  }
  *raw = v;
  return true;
}

bool insertRaw(const DbcSignal& s, uint64_t raw, uint8_t* data, size_t len, std::string* why) {
  if (!checkLength(s, len, why)) return false;
  raw &= lowMask(s.length);
  if (s.little_endian) {
    uint32_t done = 0, bit = s.start_bit;
    while (done < s.length) {
      uint32_t off = bit % 8, n = std::min(8 - off, s.length - done);
      uint8_t mask = static_cast<uint8_t>(lowMask(n) << off);
      uint8_t piece = static_cast<uint8_t>(((raw >> done) & lowMask(n)) << off);
      data[bit / 8] = static_cast<uint8_t>((data[bit / 8] & ~mask) | piece);
      done += n;
      bit += n;
    }
  } else {
    uint32_t left = s.length, byte = s.start_bit / 8, top = s.start_bit % 8;
    while (left > 0) {
      uint32_t n = std::min(top + 1, left);
      uint32_t shift = top + 1 - n;
      uint8_t mask = static_cast<uint8_t>(lowMask(n) << shift);
      uint8_t piece = static_cast<uint8_t>(((raw >> (left - n)) & lowMask(n)) << shift);
      data[byte] = static_cast<uint8_t>((data[byte] & ~mask) | piece);
      left -= n;
      ++byte;
      top = 7;
    }
  }
  return true;
}

double rawToPhysical(const DbcSignal& s, uint64_t raw) {
  double v = 0.0;
  if (s.value_type == DbcValueType::kFloat32) {
    uint32_t bits = static_cast<uint32_t>(raw);
    float f = 0;
    std::memcpy(&f, &bits, sizeof f);
    v = f;
  } else if (s.value_type == DbcValueType::kFloat64) {
    std::memcpy(&v, &raw, sizeof v);
  } else if (s.is_signed) {
    if (s.length < 64 && (raw >> (s.length - 1)) & 1) raw |= ~lowMask(s.length);
    v = static_cast<double>(static_cast<int64_t>(raw));
  } else {
    v = static_cast<double>(raw);
  }
  return v * s.factor + s.offset;
}

uint64_t physicalToRaw(const DbcSignal& s, double value) {
  double scaled = s.factor != 0.0 ? (value - s.offset) / s.factor : 0.0;
  if (s.value_type == DbcValueType::kFloat32) {
    float f = std::fabs(scaled) > std::numeric_limits<float>::max()
                  ? std::copysign(std::numeric_limits<float>::infinity(),
                                  static_cast<float>(scaled > 0 ? 1 : -1))
                  : static_cast<float>(scaled);
    uint32_t bits = 0;
    std::memcpy(&bits, &f, sizeof bits);
    return bits;
  }
  if (s.value_type == DbcValueType::kFloat64) {
    uint64_t bits = 0;
    std::memcpy(&bits, &scaled, sizeof bits);
    return bits;
  }
  double r = std::nearbyint(scaled);
  if (std::isnan(r)) r = 0.0;
  if (s.is_signed) {
    double lo = -std::ldexp(1.0, static_cast<int>(s.length) - 1);
    double hi = std::ldexp(1.0, static_cast<int>(s.length) - 1) - 1.0;
    int64_t i = r <= lo ? static_cast<int64_t>(lo)
                        : (r >= hi ? (s.length >= 64 ? INT64_MAX : static_cast<int64_t>(hi))
                                   : static_cast<int64_t>(r));
    return static_cast<uint64_t>(i) & lowMask(s.length);
  }
  if (r <= 0.0) return 0;
  double hi = std::ldexp(1.0, static_cast<int>(s.length)) - 1.0;
  if (r >= hi) return lowMask(s.length);
  return static_cast<uint64_t>(r);
}

bool decodeSignal(const DbcSignal& s, const uint8_t* data, size_t len, double* value,
                  std::string* why) {
  uint64_t raw = 0;
  if (!extractRaw(s, data, len, &raw, why)) return false;
  *value = rawToPhysical(s, raw);
  return true;
}

bool encodeSignal(const DbcSignal& s, double value, uint8_t* data, size_t len, std::string* why) {
  return insertRaw(s, physicalToRaw(s, value), data, len, why);
}

bool decodeMessage(const DbcMessage& m, const uint8_t* data, size_t len,
                   std::vector<DecodedSignal>* out, std::string* why) {
  out->clear();
  // Pass 1: signals that are always present (plain signals and the top multiplexor).
  for (const auto& s : m.signals) {
    if (s.mux_role != DbcMuxRole::kNone && s.mux_role != DbcMuxRole::kMultiplexor) continue;
    DecodedSignal d{&s, 0, 0.0};
    if (!extractRaw(s, data, len, &d.raw, why)) {
      if (why) *why = "message " + m.name + ": " + *why;
      return false;
    }
    d.value = rawToPhysical(s, d.raw);
    out->push_back(d);
  }
  // Further passes: multiplexed signals whose multiplexor is decoded and selects them
  // (repeated for nested multiplexing via mNM signals).
  std::vector<bool> done(m.signals.size(), false);
  bool progress = true;
  while (progress) {
    progress = false;
    for (size_t i = 0; i < m.signals.size(); ++i) {
      const DbcSignal& s = m.signals[i];
      if (done[i] || s.multiplexor.empty()) continue;
      const DecodedSignal* sw = nullptr;
      for (const auto& d : *out)
        if (d.signal->name == s.multiplexor) sw = &d;
      if (!sw) continue;
      done[i] = true;
      progress = true;
      uint64_t sel = sw->raw;
      bool selected = false;
      for (const auto& r : s.mux_ranges) selected = selected || (sel >= r.first && sel <= r.second);
      if (!selected) continue;
      DecodedSignal d{&s, 0, 0.0};
      if (!extractRaw(s, data, len, &d.raw, why)) {
        if (why) *why = "message " + m.name + ": " + *why;
        return false;
      }
      d.value = rawToPhysical(s, d.raw);
      out->push_back(d);
    }
  }
  return true;
}

}  // namespace vcalib
