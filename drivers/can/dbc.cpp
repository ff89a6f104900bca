// DBC text parser: tokenizer and statement parser, tolerant of the quirks of real files.
#include "vcalib/drivers/can/dbc.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace vcalib {

namespace {

constexpr uint32_t kExtendedFlag = 0x80000000u;
constexpr uint32_t kMaxExtendedId = 0x1FFFFFFFu;
constexpr uint32_t kMaxStandardId = 0x7FFu;
constexpr size_t kMaxErrors = 100;

struct Token {
  enum class Kind { kWord, kString, kPunct, kEnd };
  Kind kind = Kind::kEnd;
  std::string_view text;  ///< kString: contents between the quotes, escapes not yet resolved
  int line = 0;
  int column = 0;
  bool line_start = false;  ///< first token on its line
};

bool isPunct(char c) {
  return c == ':' || c == ';' || c == '|' || c == '@' || c == '(' || c == ')' || c == ',' ||
         c == '[' || c == ']';
}

bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f';
}

/// Splits text into tokens. Returns false (with *bad) on an unterminated string.
bool tokenize(std::string_view text, std::vector<Token>* out, Token* bad) {
  int line = 1;
  size_t line_begin = 0;
  bool line_start = true;
  size_t i = 0;
  while (i < text.size()) {
    char c = text[i];
    if (c == '\n') {
      ++line;
      line_begin = ++i;
      line_start = true;
      continue;
    }
    if (isSpace(c)) {
      ++i;
      continue;
    }
    if (c == '/' && i + 1 < text.size() && text[i + 1] == '/') {  // comment to end of line
      while (i < text.size() && text[i] != '\n') ++i;
      continue;
    }
    Token t;
    t.line = line;
    t.column = static_cast<int>(i - line_begin) + 1;
    t.line_start = line_start;
    line_start = false;
    if (c == '"') {
      size_t j = i + 1;
      int str_line = line;
      size_t str_line_begin = line_begin;
      while (j < text.size() && text[j] != '"') {
        if (text[j] == '\\' && j + 1 < text.size()) {
          if (text[j + 1] == '\n') {
            ++str_line;
            str_line_begin = j + 2;
          }
          j += 2;
          continue;
        }
        if (text[j] == '\n') {
          ++str_line;
          str_line_begin = j + 1;
        }
        ++j;
      }
      if (j >= text.size()) {
        t.kind = Token::Kind::kString;
        *bad = t;
        return false;
      }
      t.kind = Token::Kind::kString;
      t.text = text.substr(i + 1, j - i - 1);
      line = str_line;
      line_begin = str_line_begin;
      i = j + 1;
    } else if (isPunct(c)) {
      t.kind = Token::Kind::kPunct;
      t.text = text.substr(i, 1);
      ++i;
    } else {
      size_t j = i;
      while (j < text.size() && !isSpace(text[j]) && !isPunct(text[j]) && text[j] != '"') ++j;
      t.kind = Token::Kind::kWord;
      t.text = text.substr(i, j - i);
      i = j;
    }
    out->push_back(t);
  }
  Token end;
  end.kind = Token::Kind::kEnd;
  end.line = line;
  end.column = static_cast<int>(text.size() - line_begin) + 1;
  end.line_start = true;
  out->push_back(end);
  return true;
}

std::string unescape(std::string_view s) {
  std::string r;
  r.reserve(s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '\\' && i + 1 < s.size() && (s[i + 1] == '"' || s[i + 1] == '\\')) ++i;
    r += s[i];
  }
  return r;
}

bool parseU64(std::string_view s, uint64_t* v) {
  if (s.empty()) return false;
  auto r = std::from_chars(s.data(), s.data() + s.size(), *v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

bool parseI64(std::string_view s, int64_t* v) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  auto r = std::from_chars(s.data(), s.data() + s.size(), *v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

bool parseDouble(std::string_view s, double* v) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  auto r = std::from_chars(s.data(), s.data() + s.size(), *v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

/// Statements that end at the end of their line rather than at ';'.
bool isLineKeyword(std::string_view w) {
  return w == "VERSION" || w == "BS_" || w == "BU_" || w == "BO_" || w == "SG_" || w == "NS_";
}

/// Statements that are recognised and skipped up to their ';'.
bool isSkippedKeyword(std::string_view w) {
  static constexpr std::string_view kSkipped[] = {
      "EV_",           "ENVVAR_DATA_",   "SGTYPE_",
      "SGTYPE_VAL_",   "BA_DEF_SGTYPE_", "BA_SGTYPE_",
      "SIG_TYPE_REF_", "SIG_GROUP_",     "SIGTYPE_VALTYPE_",
      "BA_DEF_REL_",   "BA_REL_",        "BA_DEF_DEF_REL_",
      "BU_SG_REL_",    "BU_EV_REL_",     "BU_BO_REL_",
      "CAT_DEF_",      "CAT_",           "FILTER",
      "NS_DESC_",      "EV_DATA_",       "BO_TX_BU_",
      "VAL_TABLE_",    "SG_MUL_VAL_"};
  for (auto k : kSkipped)
    if (w == k) return true;
  return false;
}

bool isStatementKeyword(std::string_view w) {
  return isLineKeyword(w) || isSkippedKeyword(w) || w == "CM_" || w == "BA_DEF_" ||
         w == "BA_DEF_DEF_" || w == "BA_" || w == "VAL_" || w == "SIG_VALTYPE_";
}

class Parser {
 public:
  Parser(const std::vector<Token>& tokens, const std::string& file, Dbc* out,
         std::vector<DbcDiagnostic>* diags)
      : toks_(tokens), file_(file), dbc_(out), diags_(diags) {}

  bool run() {
    while (peek().kind != Token::Kind::kEnd && errors_ < kMaxErrors) {
      const Token& t = next();
      if (t.kind != Token::Kind::kWord || !isStatementKeyword(t.text)) {
        error(t, "unexpected '" + std::string(t.text) + "', expected a DBC keyword");
        skipLine(t.line);
        continue;
      }
      statement(t);
    }
    resolveMultiplexors();
    return errors_ == 0;
  }

 private:
  const Token& peek(size_t k = 0) const {
    size_t i = pos_ + k;
    return i < toks_.size() ? toks_[i] : toks_.back();
  }
  const Token& next() {
    const Token& t = peek();
    if (pos_ < toks_.size() - 1) ++pos_;
    return t;
  }

  void diag(const Token& t, DbcSeverity sev, const std::string& msg) {
    if (sev == DbcSeverity::kError) ++errors_;
    if (diags_) diags_->push_back({file_, t.line, t.column, sev, msg});
  }
  void error(const Token& t, const std::string& msg) { diag(t, DbcSeverity::kError, msg); }
  void warning(const Token& t, const std::string& msg) { diag(t, DbcSeverity::kWarning, msg); }

  /// Skips the remaining tokens of the given line.
  void skipLine(int line) {
    while (peek().kind != Token::Kind::kEnd && peek().line == line) next();
  }

  /// True when the next token starts a new statement on a later line (a missing ';').
  bool atNextStatement() const {
    const Token& t = peek();
    return t.kind == Token::Kind::kEnd ||
           (t.line_start && t.kind == Token::Kind::kWord && isStatementKeyword(t.text));
  }

  /// Consumes up to and including ';'. A missing ';' before the next statement is a warning.
  void endStatement(const Token& kw) {
    while (true) {
      const Token& t = peek();
      if (t.kind == Token::Kind::kPunct && t.text == ";") {
        next();
        return;
      }
      if (atNextStatement()) {
        warning(kw, std::string(kw.text) + " statement without its ';'");
        return;
      }
      next();
    }
  }

  /// Expects ';' right here (or, as a quirk, a missing one before the next statement).
  bool expectSemicolon(const Token& kw) {
    const Token& t = peek();
    if (t.kind == Token::Kind::kPunct && t.text == ";") {
      next();
      return true;
    }
    if (atNextStatement()) {
      warning(kw, std::string(kw.text) + " statement without its ';'");
      return true;
    }
    error(t, "expected ';' after " + std::string(kw.text) + ", got '" + std::string(t.text) + "'");
    endStatement(kw);
    return false;
  }

  bool expectPunct(char c, const Token& kw) {
    const Token& t = peek();
    if (t.kind == Token::Kind::kPunct && t.text[0] == c) {
      next();
      return true;
    }
    error(t, std::string("expected '") + c + "' in " + std::string(kw.text) + ", got '" +
                 std::string(t.text) + "'");
    return false;
  }

  bool word(const Token& kw, const char* what, std::string_view* w) {
    const Token& t = peek();
    if (t.kind != Token::Kind::kWord) {
      error(t, std::string("expected ") + what + " in " + std::string(kw.text) + ", got '" +
                   std::string(t.text) + "'");
      return false;
    }
    *w = next().text;
    return true;
  }

  bool number(const Token& kw, const char* what, double* v) {
    const Token& t = peek();
    if (t.kind != Token::Kind::kWord || !parseDouble(t.text, v)) {
      error(t, std::string("expected ") + what + " (a number) in " + std::string(kw.text) +
                   ", got '" + std::string(t.text) + "'");
      return false;
    }
    next();
    return true;
  }

  bool unsignedNumber(const Token& kw, const char* what, uint64_t* v) {
    const Token& t = peek();
    if (t.kind != Token::Kind::kWord || !parseU64(t.text, v)) {
      error(t, std::string("expected ") + what + " (an unsigned integer) in " +
                   std::string(kw.text) + ", got '" + std::string(t.text) + "'");
      return false;
    }
    next();
    return true;
  }

  bool string(const Token& kw, const char* what, std::string* s) {
    const Token& t = peek();
    if (t.kind != Token::Kind::kString) {
      error(t, std::string("expected ") + what + " (a quoted string) in " + std::string(kw.text) +
                   ", got '" + std::string(t.text) + "'");
      return false;
    }
    *s = unescape(next().text);
    return true;
  }

  void statement(const Token& kw) {
    std::string_view k = kw.text;
    bool ok = true;
    if (k == "VERSION") {
      ok = string(kw, "version", &dbc_->version);
    } else if (k == "NS_") {
      ok = symbols(kw);
    } else if (k == "BS_") {
      ok = expectPunct(':', kw);
      skipLine(kw.line);  // bit timing: obsolete, ignored
    } else if (k == "BU_") {
      ok = expectPunct(':', kw);
      // Node names may continue on the following lines (one per line in some files).
      while (ok && peek().kind == Token::Kind::kWord && !atNextStatement())
        dbc_->nodes.emplace_back(next().text);
    } else if (k == "BO_") {
      ok = message(kw);
    } else if (k == "SG_") {
      ok = signal(kw);
    } else if (k == "CM_") {
      ok = comment(kw);
    } else if (k == "BA_DEF_DEF_") {
      ok = attributeDefault(kw);
    } else if (k == "BA_") {
      ok = attribute(kw);
    } else if (k == "VAL_") {
      ok = valueDescriptions(kw);
    } else if (k == "SIG_VALTYPE_") {
      ok = signalValueType(kw);
    } else if (k == "SG_MUL_VAL_") {
      ok = multiplexRanges(kw);
    } else {  // BA_DEF_ and the skipped statements: kept as nothing, never fatal
      endStatement(kw);
      return;
    }
    if (!ok) {
      recover(kw);
    } else if (isLineKeyword(k) && peek().kind != Token::Kind::kEnd && peek().line == kw.line &&
               k != "NS_") {
      error(peek(),
            "unexpected '" + std::string(peek().text) + "' at the end of " + std::string(k));
      skipLine(kw.line);
    }
  }

  /// After an error: line statements skip their line, others skip to their ';'.
  void recover(const Token& kw) {
    if (isLineKeyword(kw.text)) {
      skipLine(kw.line);
      return;
    }
    while (true) {
      const Token& t = peek();
      if (t.kind == Token::Kind::kEnd) return;
      if (t.kind == Token::Kind::kPunct && t.text == ";") {
        next();
        return;
      }
      if (t.line_start && t.kind == Token::Kind::kWord && isStatementKeyword(t.text)) return;
      next();
    }
  }

  /// NS_ : followed by indented symbol names on the following lines.
  bool symbols(const Token& kw) {
    if (!expectPunct(':', kw)) return false;
    skipLine(kw.line);
    while (peek().kind == Token::Kind::kWord && peek().column > 1 && peek().line > kw.line)
      skipLine(peek().line);
    return true;
  }

  bool messageId(const Token& kw, const Token& at, uint64_t raw, uint32_t* id, bool* extended) {
    if (raw > 0xFFFFFFFFull) {
      error(at, "message id " + std::to_string(raw) + " does not fit 32 bits in " +
                    std::string(kw.text));
      return false;
    }
    uint32_t v = static_cast<uint32_t>(raw);
    *extended = (v & kExtendedFlag) != 0;
    *id = v & ~kExtendedFlag;
    if (!*extended && *id > kMaxStandardId) *extended = true;
    return true;
  }

  bool message(const Token& kw) {
    current_ = nullptr;
    const Token& id_tok = peek();
    uint64_t raw_id = 0;
    if (!unsignedNumber(kw, "message id", &raw_id)) return false;
    DbcMessage m;
    m.line = kw.line;
    if (!messageId(kw, id_tok, raw_id, &m.id, &m.extended)) return false;
    std::string_view name;
    if (!word(kw, "message name", &name)) return false;
    m.name = name;
    if (!expectPunct(':', kw)) return false;
    const Token& dlc_tok = peek();
    uint64_t dlc = 0;
    if (!unsignedNumber(kw, "message length", &dlc)) return false;
    if (dlc > 64) {
      error(dlc_tok, "message " + m.name + " length " + std::to_string(dlc) + " exceeds 64 bytes");
      return false;
    }
    m.dlc = static_cast<uint32_t>(dlc);
    if (peek().line == kw.line && peek().kind == Token::Kind::kWord) m.transmitter = next().text;
    pseudo_ = m.name == "VECTOR__INDEPENDENT_SIG_MSG";  // holds signals of no message
    if (pseudo_) {
      pseudo_ids_.push_back(raw_id);
      return true;
    }
    if (m.id > kMaxExtendedId) {
      warning(id_tok, "message " + m.name + " id " + std::to_string(raw_id) +
                          " has bits above the 29-bit id set: taken as 29-bit id " +
                          std::to_string(m.id & kMaxExtendedId));
      m.id &= kMaxExtendedId;
    } else if (!(raw_id & kExtendedFlag) && m.extended)
      warning(id_tok, "message " + m.name + " id " + std::to_string(m.id) +
                          " > 0x7FF without the extended flag: taken as a 29-bit id");
    for (const auto& other : dbc_->messages) {
      if (other.id == m.id && other.extended == m.extended) {
        error(id_tok, "message " + m.name + " reuses the id of " + other.name + " (line " +
                          std::to_string(other.line) + ")");
        return false;
      }
    }
    dbc_->messages.push_back(std::move(m));
    current_ = &dbc_->messages.back();
    return true;
  }

  bool muxWord(const Token& t, DbcSignal* s) {
    std::string_view w = t.text;
    if (w == "M") {
      s->mux_role = DbcMuxRole::kMultiplexor;
      return true;
    }
    if (w == "m") {  // quirk: a lower-case multiplexor indicator
      warning(t, "multiplexor indicator 'm' of signal " + s->name + " taken as 'M'");
      s->mux_role = DbcMuxRole::kMultiplexor;
      return true;
    }
    if (w.size() < 2 || w[0] != 'm') return false;
    w.remove_prefix(1);
    bool also_mux = false;
    if (w.back() == 'M') {
      also_mux = true;
      w.remove_suffix(1);
    }
    uint64_t v = 0;
    if (!parseU64(w, &v)) return false;
    s->mux_role = also_mux ? DbcMuxRole::kMultiplexedMultiplexor : DbcMuxRole::kMultiplexed;
    s->mux_ranges = {{v, v}};
    return true;
  }

  /// Number of bytes a signal occupies counted from byte 0 (for the range check).
  static uint32_t bytesSpanned(const DbcSignal& s) {
    if (s.little_endian) return (s.start_bit + s.length - 1) / 8 + 1;
    uint32_t first_byte = s.start_bit / 8;
    uint32_t in_first = s.start_bit % 8 + 1;
    if (s.length <= in_first) return first_byte + 1;
    return first_byte + 1 + (s.length - in_first + 7) / 8;
  }

  bool signal(const Token& kw) {
    DbcSignal s;
    s.line = kw.line;
    std::string_view name;
    if (!word(kw, "signal name", &name)) return false;
    s.name = name;
    if (peek().kind == Token::Kind::kWord && peek().line == kw.line) {
      const Token& mt = next();
      if (!muxWord(mt, &s)) {
        error(mt, "bad multiplexer indicator '" + std::string(mt.text) + "' of signal " + s.name +
                      " (expected M, mN or mNM)");
        return false;
      }
    }
    if (!expectPunct(':', kw)) return false;
    const Token& start_tok = peek();
    uint64_t start = 0, len = 0;
    if (!unsignedNumber(kw, "start bit", &start)) return false;
    if (!expectPunct('|', kw)) return false;
    const Token& len_tok = peek();
    if (!unsignedNumber(kw, "signal length", &len)) return false;
    if (!expectPunct('@', kw)) return false;
    const Token& bo = peek();
    if (bo.kind != Token::Kind::kWord || bo.text.size() != 2 ||
        (bo.text[0] != '0' && bo.text[0] != '1') || (bo.text[1] != '+' && bo.text[1] != '-')) {
      error(bo, "expected byte order and sign (0+, 0-, 1+ or 1-) of signal " + s.name + ", got '" +
                    std::string(bo.text) + "'");
      return false;
    }
    next();
    s.little_endian = bo.text[0] == '1';
    s.is_signed = bo.text[1] == '-';
    if (!expectPunct('(', kw) || !number(kw, "factor", &s.factor) || !expectPunct(',', kw) ||
        !number(kw, "offset", &s.offset) || !expectPunct(')', kw) || !expectPunct('[', kw) ||
        !number(kw, "minimum", &s.minimum) || !expectPunct('|', kw) ||
        !number(kw, "maximum", &s.maximum) || !expectPunct(']', kw) || !string(kw, "unit", &s.unit))
      return false;
    while (peek().line == kw.line && peek().kind == Token::Kind::kWord) {
      s.receivers.emplace_back(next().text);
      if (peek().line == kw.line && peek().kind == Token::Kind::kPunct && peek().text == ",")
        next();
    }
    if (len < 1 || len > 64) {
      error(len_tok, "signal " + s.name + " length " + std::to_string(len) + " is outside 1..64");
      return false;
    }
    if (start > 511) {
      error(start_tok,
            "signal " + s.name + " start bit " + std::to_string(start) + " is outside 0..511");
      return false;
    }
    s.start_bit = static_cast<uint32_t>(start);
    s.length = static_cast<uint32_t>(len);
    if (s.factor == 0.0) warning(kw, "signal " + s.name + " has factor 0");
    if (pseudo_) return true;
    if (!current_) {
      error(kw, "SG_ " + s.name + " outside a BO_ message");
      return false;
    }
    if (!s.little_endian && s.length > 1 && bytesSpanned(s) > 64) {
      error(start_tok, "Motorola signal " + s.name + " runs past byte 64");
      return false;
    }
    if (bytesSpanned(s) > current_->dlc)
      warning(start_tok, "signal " + s.name + " needs " + std::to_string(bytesSpanned(s)) +
                             " bytes but message " + current_->name + " declares " +
                             std::to_string(current_->dlc));
    if (current_->signal(s.name)) {
      error(kw, "signal " + s.name + " defined twice in message " + current_->name);
      return false;
    }
    current_->signals.push_back(std::move(s));
    return true;
  }

  /// The message a raw id (as written in the file) refers to; nullptr for unknown ids and the
  /// pseudo message.
  DbcMessage* findMessage(uint64_t raw_id) {
    if (raw_id > 0xFFFFFFFFull || isPseudoId(raw_id)) return nullptr;
    uint32_t id = static_cast<uint32_t>(raw_id) & ~kExtendedFlag;
    bool extended = (raw_id & kExtendedFlag) || id > kMaxStandardId;
    id &= kMaxExtendedId;
    for (auto& m : dbc_->messages)
      if (m.id == id && m.extended == extended) return &m;
    return nullptr;
  }

  bool isPseudoId(uint64_t raw_id) const {
    for (uint64_t p : pseudo_ids_)
      if (p == raw_id) return true;
    return false;
  }

  DbcSignal* findSignal(DbcMessage* m, std::string_view name) {
    if (!m) return nullptr;
    for (auto& s : m->signals)
      if (s.name == name) return &s;
    return nullptr;
  }

  /// Reads "id" (and "id signal") references; unknown ones are warnings, *m/*s stay nullptr.
  bool messageRef(const Token& kw, DbcMessage** m) {
    const Token& t = peek();
    uint64_t id = 0;
    if (!unsignedNumber(kw, "message id", &id)) return false;
    *m = findMessage(id);
    if (!*m && !isPseudoId(id))
      warning(t, std::string(kw.text) + " refers to unknown message id " + std::to_string(id));
    return true;
  }

  bool signalRef(const Token& kw, DbcMessage** m, DbcSignal** s) {
    const Token& id_tok = peek();
    uint64_t id = 0;
    if (!unsignedNumber(kw, "message id", &id)) return false;
    *m = findMessage(id);
    const Token& st = peek();
    std::string_view name;
    if (!word(kw, "signal name", &name)) return false;
    *s = findSignal(*m, name);
    if (!*m && !isPseudoId(id))
      warning(id_tok, std::string(kw.text) + " refers to unknown message id " + std::to_string(id));
    else if (*m && !*s)
      warning(st, std::string(kw.text) + " refers to unknown signal " + std::string(name) +
                      " of message " + (*m)->name);
    return true;
  }

  bool comment(const Token& kw) {
    std::string text;
    const Token& t = peek();
    if (t.kind == Token::Kind::kString) {
      string(kw, "comment", &text);
      dbc_->comment = text;
      return expectSemicolon(kw);
    }
    std::string_view what;
    uint64_t id = 0;
    if (t.kind == Token::Kind::kWord && parseU64(t.text, &id)) {  // quirk: "CM_ id" for BO_
      warning(t, "CM_ " + std::string(t.text) + " without BO_: taken as a message comment");
      what = "BO_";
    } else if (!word(kw, "object type (BU_, BO_, SG_, EV_) or a comment", &what)) {
      return false;
    }
    if (what == "BO_") {
      DbcMessage* m = nullptr;
      if (!messageRef(kw, &m) || !string(kw, "comment", &text)) return false;
      if (m) m->comment = text;
    } else if (what == "SG_" && peek(1).kind == Token::Kind::kString) {
      // Quirk: "CM_ SG_ id "text";" without the signal name: kept on the message.
      warning(peek(), "CM_ SG_ without a signal name: taken as a message comment");
      DbcMessage* m = nullptr;
      if (!messageRef(kw, &m) || !string(kw, "comment", &text)) return false;
      if (m) m->comment = text;
    } else if (what == "SG_") {
      DbcMessage* m = nullptr;
      DbcSignal* s = nullptr;
      if (!signalRef(kw, &m, &s) || !string(kw, "comment", &text)) return false;
      if (s) s->comment = text;
    } else if (what == "BU_" || what == "EV_") {
      std::string_view name;
      if (!word(kw, "name", &name) || !string(kw, "comment", &text)) return false;
    } else {
      error(t, "unknown comment object type '" + std::string(what) + "'");
      return false;
    }
    return expectSemicolon(kw);
  }

  /// An attribute value: a number, a quoted string or an enum word.
  bool attributeValue(const Token& kw, std::string* value) {
    const Token& t = peek();
    if (t.kind == Token::Kind::kString) {
      *value = unescape(next().text);
      return true;
    }
    if (t.kind == Token::Kind::kWord) {
      *value = next().text;
      return true;
    }
    error(t, "expected an attribute value in " + std::string(kw.text) + ", got '" +
                 std::string(t.text) + "'");
    return false;
  }

  bool attributeDefault(const Token& kw) {
    std::string name, value;
    if (!string(kw, "attribute name", &name) || !attributeValue(kw, &value)) return false;
    dbc_->attribute_defaults[name] = value;
    return expectSemicolon(kw);
  }

  bool attribute(const Token& kw) {
    DbcAttribute a;
    if (!string(kw, "attribute name", &a.name)) return false;
    const Token& t = peek();
    if (t.kind == Token::Kind::kWord &&
        (t.text == "BU_" || t.text == "BO_" || t.text == "SG_" || t.text == "EV_")) {
      a.object_type = next().text;
      std::string_view w;
      if (a.object_type == "SG_") {
        DbcMessage* m = nullptr;
        DbcSignal* s = nullptr;
        a.object = std::string(peek().text) + " " + std::string(peek(1).text);
        if (!signalRef(kw, &m, &s)) return false;
      } else if (a.object_type == "BO_") {
        DbcMessage* m = nullptr;
        const Token& id_tok = peek();
        if (!messageRef(kw, &m)) return false;
        a.object = id_tok.text;
      } else {
        if (!word(kw, "object name", &w)) return false;
        a.object = w;
      }
    }
    if (!attributeValue(kw, &a.value)) return false;
    dbc_->attributes.push_back(std::move(a));
    return expectSemicolon(kw);
  }

  bool valueDescriptions(const Token& kw) {
    const Token& first = peek();
    DbcMessage* m = nullptr;
    DbcSignal* s = nullptr;
    uint64_t id = 0;
    if (first.kind == Token::Kind::kWord && parseU64(first.text, &id)) {
      if (!signalRef(kw, &m, &s)) return false;
    } else {  // VAL_ of an environment variable
      std::string_view envvar;
      if (!word(kw, "message id or environment variable", &envvar)) return false;
    }
    while (true) {
      const Token& t = peek();
      if (t.kind == Token::Kind::kPunct && t.text == ";") break;
      if (atNextStatement()) break;
      int64_t v = 0;
      if (t.kind != Token::Kind::kWord || !parseI64(t.text, &v)) {
        // Some files write raw values as floats ("1.0"): accept integral ones.
        double d = 0;
        // (Range check first: converting a double outside int64 is undefined behaviour.)
        if (t.kind == Token::Kind::kWord && parseDouble(t.text, &d) && d >= -0x1p63 && d < 0x1p63 &&
            d == std::trunc(d)) {
          v = static_cast<int64_t>(d);
        } else {
          error(t, "expected a raw value (integer) in VAL_, got '" + std::string(t.text) + "'");
          return false;
        }
      }
      next();
      std::string text;
      if (!string(kw, "value description", &text)) return false;
      if (s) s->value_descriptions[v] = std::move(text);
    }
    return expectSemicolon(kw);
  }

  bool signalValueType(const Token& kw) {
    DbcMessage* m = nullptr;
    DbcSignal* s = nullptr;
    if (!signalRef(kw, &m, &s)) return false;
    if (peek().kind == Token::Kind::kPunct && peek().text == ":") next();
    const Token& t = peek();
    uint64_t type = 0;
    if (!unsignedNumber(kw, "value type", &type)) return false;
    if (type > 2) {
      error(t, "SIG_VALTYPE_ " + std::to_string(type) + " is not 0, 1 (float) or 2 (double)");
      return false;
    }
    if (s) {
      s->value_type = type == 1 ? DbcValueType::kFloat32
                                : (type == 2 ? DbcValueType::kFloat64 : DbcValueType::kInteger);
      uint32_t need = type == 1 ? 32 : (type == 2 ? 64 : s->length);
      if (s->length != need) {
        error(t, "signal " + s->name + " is a float of " + std::to_string(need) +
                     " bits but has length " + std::to_string(s->length));
        return false;
      }
    }
    return expectSemicolon(kw);
  }

  /// SG_MUL_VAL_ id signal multiplexor a-b, c-d ;
  bool multiplexRanges(const Token& kw) {
    DbcMessage* m = nullptr;
    DbcSignal* s = nullptr;
    if (!signalRef(kw, &m, &s)) return false;
    std::string_view mux;
    if (!word(kw, "multiplexor name", &mux)) return false;
    std::vector<std::pair<uint64_t, uint64_t>> ranges;
    while (peek().kind == Token::Kind::kWord) {
      const Token& t = next();
      std::string_view r = t.text;
      size_t dash = r.find('-');
      uint64_t lo = 0, hi = 0;
      if (dash == std::string_view::npos || !parseU64(r.substr(0, dash), &lo) ||
          !parseU64(r.substr(dash + 1), &hi) || hi < lo) {
        error(t, "bad multiplexor value range '" + std::string(r) + "' (expected lo-hi)");
        return false;
      }
      ranges.emplace_back(lo, hi);
      if (peek().kind == Token::Kind::kPunct && peek().text == ",") next();
    }
    if (s) {
      if (!findSignal(m, mux)) {
        error(kw, "SG_MUL_VAL_ multiplexor " + std::string(mux) + " is not a signal of " + m->name);
        return false;
      }
      s->multiplexor = mux;
      s->mux_ranges = std::move(ranges);
    }
    return expectSemicolon(kw);
  }

  /// Links each mN signal without SG_MUL_VAL_ to its message's multiplexor.
  void resolveMultiplexors() {
    for (auto& m : dbc_->messages) {
      const DbcSignal* top = nullptr;
      int tops = 0;
      for (const auto& s : m.signals) {
        if (s.mux_role == DbcMuxRole::kMultiplexor) {
          top = &s;
          ++tops;
        }
      }
      for (auto& s : m.signals) {
        bool multiplexed = s.mux_role == DbcMuxRole::kMultiplexed ||
                           s.mux_role == DbcMuxRole::kMultiplexedMultiplexor;
        if (!multiplexed || !s.multiplexor.empty()) continue;
        Token at;
        at.line = s.line;
        at.column = 1;
        if (tops != 1) {
          error(at, "multiplexed signal " + s.name + " of message " + m.name + " has " +
                        (tops == 0 ? std::string("no") : std::string("more than one")) +
                        " multiplexor (M) signal and no SG_MUL_VAL_");
          continue;
        }
        s.multiplexor = top->name;
      }
    }
  }

  const std::vector<Token>& toks_;
  size_t pos_ = 0;
  const std::string& file_;
  Dbc* dbc_;
  std::vector<DbcDiagnostic>* diags_;
  DbcMessage* current_ = nullptr;
  bool pseudo_ = false;
  std::vector<uint64_t> pseudo_ids_;
  size_t errors_ = 0;
};

}  // namespace

const DbcSignal* DbcMessage::signal(std::string_view signal_name) const {
  for (const auto& s : signals)
    if (s.name == signal_name) return &s;
  return nullptr;
}

const DbcMessage* Dbc::messageById(uint32_t id, bool extended) const {
  for (const auto& m : messages)
    if (m.id == id && m.extended == extended) return &m;
  return nullptr;
}

const DbcMessage* Dbc::messageByName(std::string_view name) const {
  for (const auto& m : messages)
    if (m.name == name) return &m;
  return nullptr;
}

size_t Dbc::signalCount() const {
  size_t n = 0;
  for (const auto& m : messages) n += m.signals.size();
  return n;
}

std::string DbcDiagnostic::toString() const {
  return file + ":" + std::to_string(line) + ":" + std::to_string(column) +
         (severity == DbcSeverity::kError ? ": error: " : ": warning: ") + message;
}

bool parseDbc(std::string_view text, const std::string& file_name, Dbc* out,
              std::vector<DbcDiagnostic>* diags) {
  *out = Dbc{};
  std::vector<Token> tokens;
  Token bad;
  if (!tokenize(text, &tokens, &bad)) {
    if (diags)
      diags->push_back(
          {file_name, bad.line, bad.column, DbcSeverity::kError, "unterminated string"});
    return false;
  }
  Parser parser(tokens, file_name, out, diags);
  return parser.run();
}

bool loadDbcFile(const std::string& path, Dbc* out, std::vector<DbcDiagnostic>* diags) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *out = Dbc{};
    if (diags) diags->push_back({path, 0, 0, DbcSeverity::kError, "cannot open the file"});
    return false;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return parseDbc(ss.str(), path, out, diags);
}

}  // namespace vcalib
