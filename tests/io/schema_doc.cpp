#include "schema_doc.hpp"

#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace msfam::io::testing {

namespace {
/// `/a/{x, y}` -> `/a/x`, `/a/y` (each back-quoted).
std::string expand_braces(const std::string& line) {
  static const std::regex brace("`([^`{}]*)\\{([^`{}]*)\\}`");
  std::string out;
  auto begin = std::sregex_iterator(line.begin(), line.end(), brace);
  std::size_t last = 0;
  for (auto it = begin; it != std::sregex_iterator(); ++it) {
    const auto& m = *it;
    out += line.substr(last, static_cast<std::size_t>(m.position()) - last);
    std::stringstream names(m[2].str());
    std::string name;
    bool first = true;
    while (std::getline(names, name, ',')) {
      name.erase(0, name.find_first_not_of(' '));
      name.erase(name.find_last_not_of(' ') + 1);
      out += (first ? "`" : ", `") + m[1].str() + name + "`";
      first = false;
    }
    last = static_cast<std::size_t>(m.position() + m.length());
  }
  return out + line.substr(last);
}
}  // namespace

SchemaDoc::SchemaDoc(const std::string& name) {
  const std::string path = std::string(MSFAM_SCHEMA_DIR) + "/" + name;
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string line, paragraph;
  std::vector<std::string> group;
  auto flush = [&] {
    if (!paragraph.empty()) units_.push_back({group, expand_braces(paragraph)});
    paragraph.clear();
  };
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0 || line.rfind("### ", 0) == 0) {
      // the groups a heading names: "### /families/lower, /families/upper (one row ...)"
      flush();
      group.clear();
      std::stringstream words(line.substr(line.find(' ') + 1));
      std::string word;
      while (words >> word && word.rfind('/', 0) == 0) {
        if (word.back() == ',') word.pop_back();
        group.push_back(word);
      }
    } else if (line.rfind('|', 0) == 0) {
      // a table row: names, shape and type cells; the meaning (last cell) may name other
      // datasets, so it is left out
      flush();
      const auto meaning = line.find_last_of('|', line.size() >= 2 ? line.size() - 2 : 0);
      units_.push_back({group, expand_braces(line.substr(0, meaning))});
    } else if (line.find_first_not_of(' ') == std::string::npos) {
      flush();
    } else {
      paragraph += " " + line;
    }
  }
  flush();
}

std::optional<std::string> SchemaDoc::type_of(const std::string& path) const {
  static const std::regex type_word("\\b(double|float64|int64|uint8|string)\\b");
  for (const auto& u : units_) {
    auto quoted = [](const std::string& name) {
      std::string q(1, '`');
      q.append(name).push_back('`');
      return q;
    };
    std::vector<std::string> names{quoted(path)};
    for (const auto& g : u.groups)
      if (path.size() > g.size() && path.compare(0, g.size(), g) == 0 && path[g.size()] == '/')
        names.push_back(quoted(path.substr(g.size() + 1)));
    for (const auto& name : names) {
      const auto at = u.text.find(name);
      if (at == std::string::npos) continue;
      std::smatch m;
      const std::string rest = u.text.substr(at + name.size());
      if (std::regex_search(rest, m, type_word)) return m[1].str() == "float64" ? "double" : m[1].str();
    }
  }
  return std::nullopt;
}

}  // namespace msfam::io::testing
