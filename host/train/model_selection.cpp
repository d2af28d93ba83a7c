#include "host/train/model_selection.h"

#include "base/error.h"

namespace oanet {

Selection parse_selection(const std::string& name) {
  for (Selection s :
       {Selection::kMap20, Selection::kMap20Ransac, Selection::kMap5Ransac, Selection::kF1})
    if (name == selection_name(s)) return s;
  throw Error("unknown --select metric '" + name + "': use map20, map20_ransac, map5_ransac or f1");
}

const char* selection_name(Selection selection) {
  switch (selection) {
    case Selection::kMap20:
      return "map20";
    case Selection::kMap20Ransac:
      return "map20_ransac";
    case Selection::kMap5Ransac:
      return "map5_ransac";
    case Selection::kF1:
      return "f1";
  }
  return "map20";
}

bool needs_ransac(Selection selection) {
  return selection == Selection::kMap20Ransac || selection == Selection::kMap5Ransac;
}

double selection_score(const ValidationResult& result, Selection selection) {
  OANET_CHECK(!needs_ransac(selection) || result.with_ransac, "internal: --select ",
              selection_name(selection), " needs a validation with RANSAC");
  switch (selection) {
    case Selection::kMap20:
      return result.map20;
    case Selection::kMap20Ransac:
      return result.map20_ransac;
    case Selection::kMap5Ransac:
      return result.map5_ransac;
    case Selection::kF1:
      return result.f_score;
  }
  return result.map20;
}

}  // namespace oanet
