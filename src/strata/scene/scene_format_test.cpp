// docs/scene-format.md against the kinds the loader reads: the `materials` and `lights` tables
// list exactly the kinds of MaterialKind and LightDesc, each row naming every one of the kind's
// fields — so a kind added without its row, a row left behind by a removed kind, or a field the
// table forgets, fails here.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <variant>

#include "strata/scene/scene.h"

namespace strata {
namespace {

// The rows of the table under the heading `## \`SECTION\``: first cell's `name` → the row.
std::map<std::string, std::string> tableRows(const std::string& section) {
  std::ifstream file(STRATA_SOURCE_DIR "/docs/scene-format.md");
  EXPECT_TRUE(file) << "docs/scene-format.md";
  std::map<std::string, std::string> rows;
  bool inside = false;
  for (std::string line; std::getline(file, line);) {
    if (line.rfind("## ", 0) == 0) inside = line.rfind("## `" + section + "`", 0) == 0;
    if (!inside || line.rfind("| `", 0) != 0) continue;
    const size_t end = line.find('`', 3);
    const std::string name = line.substr(3, end - 3);
    if (name != "type") rows[name] = line;  // the header row
  }
  return rows;
}

template <class Kinds>
void expectTableListsEveryKind(const std::string& section) {
  std::map<std::string, std::string> rows = tableRows(section);
  [&]<size_t... I>(std::index_sequence<I...>) {
    auto check = [&]<class K>(const K*) {
      const std::string name(K::kName);
      const auto row = rows.find(name);
      ASSERT_NE(row, rows.end()) << section << ": no row for the kind `" << name << "`";
      for (const char* field : K::kFields)
        EXPECT_NE(row->second.find("`" + std::string(field) + "`"), std::string::npos)
            << section << ": the row of `" << name << "` does not name its field `" << field << "`";
      rows.erase(row);
    };
    (check(static_cast<const std::variant_alternative_t<I, Kinds>*>(nullptr)), ...);
  }
  (std::make_index_sequence<std::variant_size_v<Kinds>>());
  for (const auto& [name, row] : rows)
    ADD_FAILURE() << section << ": the row `" << name << "` names no kind there is";
}

TEST(SceneFormatDoc, MaterialsTableListsEveryMaterialKindWithItsFields) {
  expectTableListsEveryKind<MaterialKind>("materials");
}

TEST(SceneFormatDoc, LightsTableListsEveryLightKindWithItsFields) {
  expectTableListsEveryKind<LightDesc>("lights");
}

}  // namespace
}  // namespace strata
