// Bit-exact extraction and insertion of DBC signals in CAN payloads, and message decoding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "vcalib/drivers/can/dbc.h"

namespace vcalib {

/// Bytes of payload a signal needs, counted from byte 0 (its last byte index + 1).
size_t signalBytesNeeded(const DbcSignal& signal);

/// Extracts the raw bits of a signal (Intel: LSB at start_bit; Motorola: MSB at start_bit in
/// DBC sawtooth numbering), right-aligned, without sign extension. False (with *why) when len
/// is shorter than the signal needs; never reads past data + len.
bool extractRaw(const DbcSignal& signal, const uint8_t* data, size_t len, uint64_t* raw,
                std::string* why);

/// Writes the low signal.length bits of raw into data (the other bits are kept). False (with
/// *why) when len is too short.
bool insertRaw(const DbcSignal& signal, uint64_t raw, uint8_t* data, size_t len, std::string* why);

/// Raw bits to physical value: sign extension, float reinterpretation, factor and offset.
double rawToPhysical(const DbcSignal& signal, uint64_t raw);

/// Physical value to raw bits: inverse of rawToPhysical, rounded to the nearest step and
/// saturated to the signal's representable range.
uint64_t physicalToRaw(const DbcSignal& signal, double value);

/// Decodes the physical value of one signal.
bool decodeSignal(const DbcSignal& signal, const uint8_t* data, size_t len, double* value,
                  std::string* why);

/// Encodes a physical value into data (see physicalToRaw).
bool encodeSignal(const DbcSignal& signal, double value, uint8_t* data, size_t len,
                  std::string* why);

/// One decoded signal of a message.
struct DecodedSignal {
  const DbcSignal* signal = nullptr;
  uint64_t raw = 0;
  double value = 0.0;
};

/// Decodes the signals present in a payload: all non-multiplexed signals, multiplexors, and the
/// multiplexed signals whose multiplexor is present with a selecting raw value. False (with
/// *why naming the message and signal) when the payload is too short for a present signal.
bool decodeMessage(const DbcMessage& message, const uint8_t* data, size_t len,
                   std::vector<DecodedSignal>* out, std::string* why);

}  // namespace vcalib
