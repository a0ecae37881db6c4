#include "travex/planning/GtspInstance.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string_view>
#include <vector>

#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"

namespace travex::planning {

GtspInstance::GtspInstance(std::string name, int n, std::vector<double> weights,
                           std::vector<std::vector<int>> sets)
    : name_(std::move(name)), n_(n), weights_(std::move(weights)), sets_(std::move(sets)) {
  const std::string who = "GTSP instance '" + name_ + "': ";
  if (n_ < 1) throw InvalidInput(who + "needs at least one node, got " + std::to_string(n_));
  const std::size_t nn = static_cast<std::size_t>(n_) * static_cast<std::size_t>(n_);
  if (weights_.size() != nn)
    throw InvalidInput(who + "weight matrix has " + std::to_string(weights_.size()) +
                       " entries, expected n² = " + std::to_string(nn));
  if (sets_.empty()) throw InvalidInput(who + "has no sets");
  set_of_.assign(static_cast<std::size_t>(n_), -1);
  for (std::size_t s = 0; s < sets_.size(); ++s) {
    if (sets_[s].empty()) throw InvalidInput(who + "set " + std::to_string(s) + " has no nodes");
    for (int v : sets_[s]) {
      if (v < 0 || v >= n_)
        throw InvalidInput(who + "set " + std::to_string(s) + " holds node " + std::to_string(v) +
                           ", outside 0.." + std::to_string(n_ - 1));
      int& owner = set_of_[static_cast<std::size_t>(v)];
      if (owner >= 0)
        throw InvalidInput(who + "node " + std::to_string(v) + " is in set " +
                           std::to_string(owner) + " and in set " + std::to_string(s));
      owner = static_cast<int>(s);
    }
  }
  for (int v = 0; v < n_; ++v)
    if (set_of_[static_cast<std::size_t>(v)] < 0)
      throw InvalidInput(who + "node " + std::to_string(v) + " is in no set");
  for (int i = 0; i < n_; ++i)
    for (int j = 0; j < n_; ++j) {
      const double w = cost(i, j);
      if (!std::isfinite(w))
        throw InvalidInput(who + "weight w(" + std::to_string(i) + ", " + std::to_string(j) +
                           ") is not finite");
      if (integral_ && w != std::floor(w)) integral_ = false;
      if (symmetric_ && i != j && w != cost(j, i)) symmetric_ = false;
    }
}

double GtspInstance::tourCost(const std::vector<int>& tour) const {
  if (tour.size() < 2) return 0.0;
  double c = 0.0;
  for (std::size_t k = 0; k < tour.size(); ++k) c += cost(tour[k], tour[(k + 1) % tour.size()]);
  return c;
}

bool GtspInstance::isTour(const std::vector<int>& tour) const {
  if (tour.size() != sets_.size()) return false;
  std::vector<char> seen(sets_.size(), 0);
  for (int v : tour) {
    if (v < 0 || v >= n_) return false;
    char& s = seen[static_cast<std::size_t>(setOf(v))];
    if (s) return false;
    s = 1;
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// GTSPLIB reader

namespace {

/// Largest DIMENSION read: its n × n matrix of doubles is 3.2 GB (the largest instance in
/// ../shared/data/gtsplib has 1032 nodes).
constexpr long kMaxNodes = 20000;

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

std::string upper(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

/// Whitespace-separated tokens over the lines of a file, remembering the line of each token.
class TokenReader {
 public:
  TokenReader(const std::vector<std::string_view>& lines, std::size_t line, std::size_t col)
      : lines_(lines), line_(line), col_(col) {}

  /// Next token, or nullopt at the end of the file.
  std::optional<std::string_view> next() {
    skipSpace();
    if (line_ >= lines_.size()) return std::nullopt;
    const std::string_view l = lines_[line_];
    const std::size_t start = col_;
    while (col_ < l.size() && !std::isspace(static_cast<unsigned char>(l[col_]))) ++col_;
    last_line_ = line_;
    return l.substr(start, col_ - start);
  }
  std::optional<std::string_view> peek() {
    const std::size_t l = line_, c = col_, ll = last_line_;
    auto t = next();
    line_ = l;
    col_ = c;
    last_line_ = ll;
    return t;
  }
  /// 1-based line number of the last token returned.
  [[nodiscard]] std::size_t lastLine() const { return last_line_ + 1; }
  /// Index of the first line after the last token read (where header parsing resumes).
  [[nodiscard]] std::size_t resumeLine() const { return last_line_ + 1; }

 private:
  void skipSpace() {
    while (line_ < lines_.size()) {
      const std::string_view l = lines_[line_];
      while (col_ < l.size() && std::isspace(static_cast<unsigned char>(l[col_]))) ++col_;
      if (col_ < l.size()) return;
      ++line_;
      col_ = 0;
    }
  }

  const std::vector<std::string_view>& lines_;
  std::size_t line_, col_;
  std::size_t last_line_ = 0;
};

template <typename T>
bool parseNumber(std::string_view tok, T& out) {
  if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
  const char* end = tok.data() + tok.size();
  auto [ptr, ec] = std::from_chars(tok.data(), end, out);
  return ec == std::errc() && ptr == end;
}

class GtsplibReader {
 public:
  explicit GtsplibReader(const std::filesystem::path& file) : file_(file) {}

  GtspInstance read() {
    load();
    std::size_t li = 0;
    while (li < lines_.size()) {
      const std::string_view line = trim(lines_[li]);
      if (line.empty()) {
        ++li;
        continue;
      }
      std::string_view key = line, value;
      std::size_t value_col = lines_[li].size();
      const std::size_t colon = line.find(':');
      if (colon != std::string_view::npos) {
        key = trim(line.substr(0, colon));
        value = trim(line.substr(colon + 1));
        value_col = static_cast<std::size_t>(line.data() - lines_[li].data()) + colon + 1;
      } else {
        const std::size_t sp = line.find_first_of(" \t");
        if (sp != std::string_view::npos) {
          key = line.substr(0, sp);
          value = trim(line.substr(sp));
          value_col = static_cast<std::size_t>(line.data() - lines_[li].data()) + sp;
        }
      }
      const std::string k = upper(key);
      if (k == "EOF") break;
      if (std::isdigit(static_cast<unsigned char>(k[0])) || k[0] == '-' || k[0] == '+' ||
          k[0] == '.')
        fail("line " + std::to_string(li + 1) + ": unexpected data '" + std::string(line) +
             "' outside a section (a section holds more entries than DIMENSION says?)");
      if (k.size() > 8 && k.compare(k.size() - 8, 8, "_SECTION") == 0) {
        TokenReader tr(lines_, li, value_col);
        readSection(k, tr, li + 1);  // li + 1: 1-based line of the keyword
        li = std::max(li + 1, tr.resumeLine());
        continue;
      }
      header(k, std::string(value), li + 1);
      ++li;
    }
    return build();
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InvalidInput(file_.string() + ": " + what);
  }

  void load() {
    std::error_code ec;
    if (std::filesystem::is_directory(file_, ec)) fail("is a folder, not a GTSPLIB file");
    std::ifstream in(file_, std::ios::binary);
    if (!in) fail("cannot open GTSPLIB file");
    // Read in chunks, refusing binary data at the first NUL byte: a binary file given by
    // mistake, or a device such as /dev/zero, was read whole into memory (587 MB in 3 s for
    // /dev/zero) before the parser could refuse it. GTSPLIB is text.
    std::vector<char> chunk(1 << 20);
    while (in) {
      in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
      const auto got = static_cast<std::size_t>(in.gcount());
      const auto nul =
          std::find(chunk.begin(), chunk.begin() + static_cast<std::ptrdiff_t>(got), '\0');
      if (nul != chunk.begin() + static_cast<std::ptrdiff_t>(got))
        fail("binary data (a NUL byte at offset " +
             std::to_string(text_.size() + static_cast<std::size_t>(nul - chunk.begin())) +
             "), not a GTSPLIB text file");
      text_.append(chunk.data(), got);
    }
    if (in.bad()) fail("read error");
    std::size_t start = 0;
    while (start <= text_.size()) {
      std::size_t end = text_.find('\n', start);
      if (end == std::string::npos) end = text_.size();
      std::string_view l(text_.data() + start, end - start);
      if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
      lines_.push_back(l);
      start = end + 1;
    }
    if (trim(text_).empty()) fail("empty file");
  }

  void header(const std::string& key, const std::string& value, std::size_t line) {
    if (key == "NAME") {
      name_ = value;
    } else if (key == "TYPE") {
      std::string_view v = value;
      const std::size_t sp = v.find_first_of(" \t(");
      type_ = upper(trim(v.substr(0, sp)));
    } else if (key == "DIMENSION") {
      long d = 0;
      if (!parseNumber(std::string_view(value), d) || d < 1 || d > 1000000)
        fail("line " + std::to_string(line) + ": bad DIMENSION '" + value +
             "' (a positive integer is expected)");
      // Every node is listed at least once in GTSP_SET_SECTION ("k " is two bytes), so a file
      // shorter than that cannot describe d nodes; and the solver holds the n × n matrix of
      // doubles, so d is capped where that matrix outgrows an on-board computer's memory. Both
      // are checked before anything is allocated (DIMENSION: 1000000 in a 10-line file asked for
      // 8 TB and ended in std::bad_alloc).
      if (static_cast<std::size_t>(d) > text_.size() / 2)
        fail("line " + std::to_string(line) + ": DIMENSION " + value + " nodes cannot fit in a " +
             std::to_string(text_.size()) + "-byte file");
      if (d > kMaxNodes)
        fail("line " + std::to_string(line) + ": DIMENSION " + value + " exceeds " +
             std::to_string(kMaxNodes) + " nodes (the weight matrix would need " +
             formatNumber(8.0 * static_cast<double>(d) * static_cast<double>(d) / 1e9, 3) + " GB)");
      n_ = static_cast<int>(d);
    } else if (key == "GTSP_SETS") {
      long m = 0;
      if (!parseNumber(std::string_view(value), m) || m < 1)
        fail("line " + std::to_string(line) + ": bad GTSP_SETS '" + value +
             "' (a positive integer is expected)");
      declared_sets_ = static_cast<int>(m);
    } else if (key == "EDGE_WEIGHT_TYPE") {
      weight_type_ = upper(value);
    } else if (key == "EDGE_WEIGHT_FORMAT") {
      weight_format_ = upper(value);
    }
    // COMMENT, DISPLAY_DATA_TYPE, NODE_COORD_TYPE and other TSPLIB keys carry nothing we need.
  }

  void needDimension(const std::string& section) const {
    if (n_ <= 0) fail("DIMENSION must be given before " + section);
  }

  std::string_view token(TokenReader& tr, const std::string& section, std::size_t got,
                         std::size_t want, const char* what) const {
    auto t = tr.next();
    if (!t)
      fail(section + " ends after " + std::to_string(got) + " of " + std::to_string(want) + " " +
           what + " (truncated file?)");
    return *t;
  }

  double number(TokenReader& tr, const std::string& section, std::size_t got, std::size_t want,
                const char* what) const {
    const std::string_view t = token(tr, section, got, want, what);
    double v = 0;
    if (!parseNumber(t, v) || !std::isfinite(v))
      fail(section + " line " + std::to_string(tr.lastLine()) + ": '" + std::string(t) +
           "' is not a number (" + what + " " + std::to_string(got + 1) + " of " +
           std::to_string(want) + ")");
    return v;
  }

  void readSection(const std::string& section, TokenReader& tr, std::size_t line) {
    if (section == "NODE_COORD_SECTION" || section == "DISPLAY_DATA_SECTION") {
      needDimension(section);
      const bool coords = section == "NODE_COORD_SECTION";
      if (coords) {
        if (have_coords_) fail("NODE_COORD_SECTION appears twice");
        have_coords_ = true;
        x_.assign(static_cast<std::size_t>(n_), 0.0);
        y_.assign(static_cast<std::size_t>(n_), 0.0);
      }
      std::vector<char> seen(static_cast<std::size_t>(n_), 0);
      const std::size_t want = static_cast<std::size_t>(n_) * 3;
      for (int i = 0; i < n_; ++i) {
        const std::size_t got = static_cast<std::size_t>(i) * 3;
        const double id = number(tr, section, got, want, "numbers");
        const double x = number(tr, section, got + 1, want, "numbers");
        const double y = number(tr, section, got + 2, want, "numbers");
        if (id != std::floor(id) || id < 1 || id > n_)
          fail(section + " line " + std::to_string(tr.lastLine()) + ": node id " +
               std::to_string(id) + " is outside 1.." + std::to_string(n_));
        const auto k = static_cast<std::size_t>(id) - 1;
        if (seen[k])
          fail(section + " line " + std::to_string(tr.lastLine()) + ": node " +
               std::to_string(k + 1) + " is listed twice");
        seen[k] = 1;
        if (coords) {
          x_[k] = x;
          y_[k] = y;
        }
      }
    } else if (section == "EDGE_WEIGHT_SECTION") {
      needDimension(section);
      if (have_weights_) fail("EDGE_WEIGHT_SECTION appears twice");
      have_weights_ = true;
      readWeights(tr);
    } else if (section == "GTSP_SET_SECTION") {
      if (have_sets_) fail("GTSP_SET_SECTION appears twice");
      have_sets_ = true;
      readSets(tr);
    } else {
      fail("line " + std::to_string(line) + ": unsupported section " + section);
    }
  }

  void readWeights(TokenReader& tr) {
    const std::string section = "EDGE_WEIGHT_SECTION";
    if (weight_format_.empty()) fail("EDGE_WEIGHT_FORMAT must be given before " + section);
    const std::size_t n = static_cast<std::size_t>(n_);
    w_.assign(n * n, 0.0);
    // Each format lists the (i, j) pairs of one triangle (or the full matrix) in a fixed order.
    // A _COL format lists the transposed order of the matching _ROW format, which for a symmetric
    // matrix is the other triangle's _ROW order.
    std::string f = weight_format_;
    if (f == "UPPER_COL")
      f = "LOWER_ROW";
    else if (f == "LOWER_COL")
      f = "UPPER_ROW";
    else if (f == "UPPER_DIAG_COL")
      f = "LOWER_DIAG_ROW";
    else if (f == "LOWER_DIAG_COL")
      f = "UPPER_DIAG_ROW";
    std::size_t want = 0;
    if (f == "FULL_MATRIX")
      want = n * n;
    else if (f == "UPPER_ROW" || f == "LOWER_ROW")
      want = n * (n - 1) / 2;
    else if (f == "UPPER_DIAG_ROW" || f == "LOWER_DIAG_ROW")
      want = n * (n + 1) / 2;
    else
      fail("EDGE_WEIGHT_FORMAT " + weight_format_ +
           " is not supported (FULL_MATRIX, UPPER_ROW, LOWER_ROW, UPPER_DIAG_ROW, "
           "LOWER_DIAG_ROW and their _COL twins)");
    std::size_t got = 0;
    auto put = [&](std::size_t i, std::size_t j, bool sym) {
      const double v = number(tr, "EDGE_WEIGHT_SECTION", got, want, "weights");
      ++got;
      w_[i * n + j] = v;
      if (sym) w_[j * n + i] = v;
    };
    if (f == "FULL_MATRIX") {
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = 0; j < n; ++j) put(i, j, false);
    } else if (f == "UPPER_ROW") {
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i + 1; j < n; ++j) put(i, j, true);
    } else if (f == "LOWER_ROW") {
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = 0; j < i; ++j) put(i, j, true);
    } else if (f == "UPPER_DIAG_ROW") {
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i; j < n; ++j) put(i, j, true);
    } else {  // LOWER_DIAG_ROW
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = 0; j <= i; ++j) put(i, j, true);
    }
  }

  void readSets(TokenReader& tr) {
    const std::string section = "GTSP_SET_SECTION";
    while (true) {
      if (declared_sets_ > 0 && static_cast<int>(sets_.size()) == declared_sets_) break;
      auto t = tr.peek();
      if (!t) {
        if (declared_sets_ > 0)
          fail(section + " ends after " + std::to_string(sets_.size()) + " of " +
               std::to_string(declared_sets_) + " sets (truncated file?)");
        break;
      }
      long id = 0;
      if (!parseNumber(*t, id)) {
        if (declared_sets_ > 0) {
          tr.next();
          fail(section + " line " + std::to_string(tr.lastLine()) + ": '" + std::string(*t) +
               "' is not a set id (" + std::to_string(sets_.size()) + " of " +
               std::to_string(declared_sets_) + " sets read)");
        }
        break;  // without GTSP_SETS the section ends at the first non-number (EOF)
      }
      tr.next();
      const std::size_t id_line = tr.lastLine();
      std::vector<int> members;
      while (true) {
        auto v = tr.next();
        if (!v)
          fail(section + ": set " + std::to_string(id) + " (line " + std::to_string(id_line) +
               ") is not terminated by -1 (truncated file?)");
        long node = 0;
        if (!parseNumber(*v, node))
          fail(section + " line " + std::to_string(tr.lastLine()) + ": '" + std::string(*v) +
               "' is not a node id (set " + std::to_string(id) + ")");
        if (node == -1) break;
        members.push_back(static_cast<int>(node));
      }
      set_ids_.push_back(id);
      set_lines_.push_back(id_line);
      sets_.push_back(std::move(members));
    }
  }

  GtspInstance build() {
    if (type_.empty() && !have_sets_) fail("missing TYPE (GTSP or AGTSP)");
    if (!type_.empty() && type_ != "GTSP" && type_ != "AGTSP") {
      if (type_ == "TSP" || type_ == "ATSP") {
        if (!have_sets_)
          fail("TYPE " + type_ + " without GTSP_SETS / GTSP_SET_SECTION is not a GTSP instance");
      } else {
        fail("TYPE " + type_ + " is not supported (GTSP or AGTSP)");
      }
    }
    if (n_ <= 0) fail("missing DIMENSION");
    if (weight_type_.empty()) fail("missing EDGE_WEIGHT_TYPE");
    const std::size_t n = static_cast<std::size_t>(n_);
    if (weight_type_ == "EUC_2D") {
      if (!have_coords_) fail("missing NODE_COORD_SECTION (EDGE_WEIGHT_TYPE EUC_2D)");
      w_.assign(n * n, 0.0);
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = 0; j < n; ++j) {
          if (i == j) continue;
          const double dx = x_[i] - x_[j], dy = y_[i] - y_[j];
          // TSPLIB nint: (int)(d + 0.5).
          w_[i * n + j] = std::floor(std::sqrt(dx * dx + dy * dy) + 0.5);
        }
    } else if (weight_type_ == "EXPLICIT") {
      if (!have_weights_) fail("missing EDGE_WEIGHT_SECTION (EDGE_WEIGHT_TYPE EXPLICIT)");
    } else {
      fail("EDGE_WEIGHT_TYPE " + weight_type_ + " is not supported (EUC_2D or EXPLICIT)");
    }
    if (!have_sets_) fail("missing GTSP_SET_SECTION");
    if (sets_.empty()) fail("GTSP_SET_SECTION has no sets");
    if (declared_sets_ > 0 && static_cast<int>(sets_.size()) != declared_sets_)
      fail("GTSP_SETS says " + std::to_string(declared_sets_) + " but GTSP_SET_SECTION has " +
           std::to_string(sets_.size()) + " sets");
    std::vector<std::size_t> owner(n, 0);  // 1-based set index, 0 = none
    std::vector<long> seen_ids;
    for (std::size_t s = 0; s < sets_.size(); ++s) {
      const std::string where = "GTSP_SET_SECTION line " + std::to_string(set_lines_[s]) +
                                ": set " + std::to_string(set_ids_[s]);
      if (std::find(seen_ids.begin(), seen_ids.end(), set_ids_[s]) != seen_ids.end())
        fail(where + " is listed twice");
      seen_ids.push_back(set_ids_[s]);
      if (sets_[s].empty()) fail(where + " has no nodes");
      for (int& v : sets_[s]) {
        if (v < 1 || v > n_)
          fail(where + " holds node " + std::to_string(v) + ", outside 1.." + std::to_string(n_));
        const auto k = static_cast<std::size_t>(v - 1);
        if (owner[k] == s + 1) fail(where + " lists node " + std::to_string(v) + " twice");
        if (owner[k] != 0)
          fail("node " + std::to_string(v) + " is in set " +
               std::to_string(set_ids_[owner[k] - 1]) + " and in set " +
               std::to_string(set_ids_[s]));
        owner[k] = s + 1;
        v -= 1;  // 0-based from here on
      }
    }
    for (std::size_t k = 0; k < n; ++k)
      if (owner[k] == 0) fail("node " + std::to_string(k + 1) + " is in no set");
    std::string name = name_.empty() ? file_.stem().string() : name_;
    try {
      return GtspInstance(std::move(name), n_, std::move(w_), std::move(sets_));
    } catch (const InvalidInput& e) {
      fail(e.what());
    }
  }

  std::filesystem::path file_;
  std::string text_;
  std::vector<std::string_view> lines_;
  std::string name_, type_, weight_type_, weight_format_;
  int n_ = 0;
  int declared_sets_ = 0;
  bool have_coords_ = false, have_weights_ = false, have_sets_ = false;
  std::vector<double> x_, y_, w_;
  std::vector<std::vector<int>> sets_;
  std::vector<long> set_ids_;
  std::vector<std::size_t> set_lines_;
};

}  // namespace

GtspInstance readGtsplib(const std::filesystem::path& file) { return GtsplibReader(file).read(); }

}  // namespace travex::planning
