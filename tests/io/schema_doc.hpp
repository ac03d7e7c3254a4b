#pragma once
// What data/schema/*.md says about a dataset: its type word, read from the document the
// way a reader reads it. The document lists datasets under headings `## /group ...`, in
// table rows (`| `a`, `b` | int64 | meaning |`) or in prose (`a` (int64), `b`, `c`
// (double)); a name may be absolute (`/diameters`) or a brace list
// (`/events/contacts/{event, change}`). The type of a name is the first type word
// (double — or float64 —, int64, uint8, string) after it in its table row or paragraph.
#include <optional>
#include <string>
#include <vector>

namespace msfam::io::testing {

class SchemaDoc {
 public:
  /// Reads data/schema/NAME (MSFAM_SCHEMA_DIR); throws if missing.
  explicit SchemaDoc(const std::string& name);
  /// The documented type of dataset `path` ("/steps/gamma"), or nothing if the document
  /// does not name it.
  [[nodiscard]] std::optional<std::string> type_of(const std::string& path) const;

 private:
  struct Unit {
    std::vector<std::string> groups;  ///< the paths the heading names (none outside a `## /...` section)
    std::string text;   ///< one table row or one paragraph, brace lists expanded
  };
  std::vector<Unit> units_;
};

}  // namespace msfam::io::testing
