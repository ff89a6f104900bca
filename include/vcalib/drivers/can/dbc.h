// DBC database model (messages, signals, multiplexing, value tables) and its text parser.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace vcalib {

/// Role of a signal in a multiplexed message (DBC `M`, `mN`, `mNM`).
enum class DbcMuxRole {
  kNone,                    ///< always present
  kMultiplexor,             ///< `M`: its raw value selects the multiplexed signals
  kMultiplexed,             ///< `mN`: present when its multiplexor's raw value is in mux_ranges
  kMultiplexedMultiplexor,  ///< `mNM`: multiplexed itself, and a multiplexor for others
};

/// Representation of the raw bits (`SIG_VALTYPE_`).
enum class DbcValueType { kInteger, kFloat32, kFloat64 };

/// One SG_ line, with what VAL_, CM_ and SIG_VALTYPE_ add to it.
struct DbcSignal {
  std::string name;
  uint32_t start_bit = 0;     ///< DBC numbering: Intel LSB, Motorola MSB ("sawtooth")
  uint32_t length = 1;        ///< bits, 1..64
  bool little_endian = true;  ///< `@1` Intel; `@0` Motorola (big endian)
  bool is_signed = false;     ///< `-`: two's complement raw value
  double factor = 1.0;        ///< physical = raw * factor + offset
  double offset = 0.0;        ///< see factor
  double minimum = 0.0;       ///< declared physical range (informative; [0|0] = none)
  double maximum = 0.0;       ///< see minimum
  std::string unit;           ///< as written, e.g. "km/h"
  std::vector<std::string> receivers;
  DbcValueType value_type = DbcValueType::kInteger;
  DbcMuxRole mux_role = DbcMuxRole::kNone;
  /// For multiplexed signals: the name of the switch signal and the raw values that select
  /// this signal (from `mN`, or from SG_MUL_VAL_ ranges).
  std::string multiplexor;
  std::vector<std::pair<uint64_t, uint64_t>> mux_ranges;
  std::map<int64_t, std::string> value_descriptions;  ///< VAL_ raw value -> text
  std::string comment;                                ///< CM_ SG_
  int line = 0;                                       ///< line of the SG_ in the file
};

/// One BO_ block.
struct DbcMessage {
  uint32_t id = 0;        ///< 11- or 29-bit identifier, without the bit-31 flag
  bool extended = false;  ///< 29-bit identifier (bit 31 set in the file, or id > 0x7FF)
  std::string name;
  uint32_t dlc = 0;  ///< declared length in bytes (up to 64 for CAN FD)
  std::string transmitter;
  std::vector<DbcSignal> signals;
  std::string comment;  ///< CM_ BO_
  int line = 0;         ///< line of the BO_ in the file

  /// The signal of that name, or nullptr.
  const DbcSignal* signal(std::string_view signal_name) const;
};

/// One BA_ assignment (kept as text; object_type is "", "BU_", "BO_", "SG_" or "EV_").
struct DbcAttribute {
  std::string name;
  std::string object_type;
  std::string object;  ///< node name, message id, "id signal" or env. variable name
  std::string value;   ///< as written (strings without quotes)
};

/// A parsed DBC file.
struct Dbc {
  std::string version;
  std::vector<std::string> nodes;  ///< BU_
  std::vector<DbcMessage> messages;
  std::vector<DbcAttribute> attributes;                   ///< BA_
  std::map<std::string, std::string> attribute_defaults;  ///< BA_DEF_DEF_ name -> value
  std::string comment;                                    ///< file-level CM_

  /// The message with that id (linear search), or nullptr.
  const DbcMessage* messageById(uint32_t id, bool extended) const;
  /// The message with that name (linear search), or nullptr.
  const DbcMessage* messageByName(std::string_view name) const;
  /// Total number of signals over all messages.
  size_t signalCount() const;
};

enum class DbcSeverity { kWarning, kError };

/// A problem found while parsing, with its place in the file (1-based line and column).
struct DbcDiagnostic {
  std::string file;
  int line = 0;
  int column = 0;
  DbcSeverity severity = DbcSeverity::kError;
  std::string message;

  /// "file:line:column: error: message".
  std::string toString() const;
};

/// Parses DBC text. Returns false when at least one error was found (out then holds what was
/// understood). Malformed statements are errors naming file, line and column; known harmless
/// quirks of real files (ids > 0x7FF without the extended flag, a missing ';', references to
/// unknown messages or signals) are warnings. diags may be nullptr.
bool parseDbc(std::string_view text, const std::string& file_name, Dbc* out,
              std::vector<DbcDiagnostic>* diags);

/// Reads and parses a DBC file; an unreadable file is one error diagnostic.
bool loadDbcFile(const std::string& path, Dbc* out, std::vector<DbcDiagnostic>* diags);

}  // namespace vcalib
