#include "host/train/training_log.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "base/atomic_file.h"
#include "base/error.h"

namespace oanet {
namespace {

constexpr const char* kStageColumns[] = {"classif", "geo", "l2", "precision", "recall"};
constexpr const char* kValidationColumns[] = {
    "val_map20", "val_map5",          "val_map10",         "val_precision",
    "val_recall", "val_f",            "val_map5_ransac",   "val_map10_ransac",
    "val_map20_ransac"};
constexpr int kValidationFields = 9;
constexpr int kRansacFields = 3;  // the last ones: empty when the validation ran without RANSAC

std::string number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.9g", value);
  return buffer;
}

std::string format_row(const LogRow& row) {
  std::ostringstream out;
  out << row.step << ',' << number(row.loss);
  for (const StageLosses& s : row.stages)
    out << ',' << number(s.classif) << ',' << number(s.geo) << ',' << number(s.l2) << ','
        << number(s.precision) << ',' << number(s.recall);
  out << ',' << row.skipped << ',' << row.degenerate << ',' << number(row.pairs_per_s);
  if (const auto& v = row.validation) {
    for (double x : {v->map20, v->map5, v->map10, v->precision, v->recall, v->f_score})
      out << ',' << number(x);
    if (v->with_ransac) {
      for (double x : {v->map5_ransac, v->map10_ransac, v->map20_ransac}) out << ',' << number(x);
    } else {
      for (int i = 0; i < kRansacFields; ++i) out << ',';
    }
  } else {
    for (int i = 0; i < kValidationFields; ++i) out << ',';
  }
  return out.str();
}

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

double parse_number(const std::string& text, const std::string& where) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  OANET_CHECK(!text.empty() && end && *end == '\0', where, ": '", text, "' is not a number");
  return value;
}

LogRow parse_row(const std::string& line, int stages, const std::string& where) {
  const std::vector<std::string> f = split_fields(line);
  const std::size_t expected = 2 + 5 * static_cast<std::size_t>(stages) + 3 + kValidationFields;
  OANET_CHECK(f.size() == expected, where, ": ", f.size(), " fields, expected ", expected,
              " (was the log written for a model with ", stages, " stages?)");
  LogRow row;
  std::size_t k = 0;
  row.step = static_cast<std::int64_t>(parse_number(f[k++], where));
  row.loss = parse_number(f[k++], where);
  row.stages.resize(static_cast<std::size_t>(stages));
  for (StageLosses& s : row.stages) {
    s.classif = parse_number(f[k++], where);
    s.geo = parse_number(f[k++], where);
    s.l2 = parse_number(f[k++], where);
    s.precision = parse_number(f[k++], where);
    s.recall = parse_number(f[k++], where);
    s.loss = s.classif + s.geo;
  }
  row.skipped = static_cast<std::int64_t>(parse_number(f[k++], where));
  row.degenerate = static_cast<std::int64_t>(parse_number(f[k++], where));
  row.pairs_per_s = parse_number(f[k++], where);
  if (!f[k].empty()) {
    ValidationResult v;
    for (double* x : {&v.map20, &v.map5, &v.map10, &v.precision, &v.recall, &v.f_score})
      *x = parse_number(f[k++], where);
    if (!f[k].empty()) {
      v.with_ransac = true;
      for (double* x : {&v.map5_ransac, &v.map10_ransac, &v.map20_ransac})
        *x = parse_number(f[k++], where);
    }
    row.validation = v;
  }
  return row;
}

}  // namespace

std::string log_header(int stages) {
  std::ostringstream header;
  header << "step,loss";
  for (int i = 0; i < stages; ++i)
    for (const char* c : kStageColumns) header << ',' << c << '_' << i;
  header << ",skipped,degenerate,pairs_per_s";
  for (const char* c : kValidationColumns) header << ',' << c;
  return header.str();
}

void visit_training_log(const std::string& path, int stages,
                        const std::function<void(const LogRow&)>& visit) {
  std::ifstream in(path);
  OANET_CHECK(in.good(), "cannot read the training log ", path,
              " (--resume needs the log of the run it continues)");
  std::string line;
  std::getline(in, line);
  OANET_CHECK(line == log_header(stages), path, ": the header does not match a ", stages,
              "-stage model's log");
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    visit(parse_row(line, stages, path + " line " + std::to_string(number)));
  }
}

std::vector<LogRow> read_training_log(const std::string& path, int stages) {
  std::vector<LogRow> rows;
  visit_training_log(path, stages, [&](const LogRow& row) { rows.push_back(row); });
  return rows;
}

TrainingLog::TrainingLog(std::string path, int stages, std::int64_t resume_step)
    : path_(std::move(path)), stages_(stages) {
  // Rewritten atomically: a run killed here still has the log it resumes from.
  std::string contents = log_header(stages_) + "\n";
  if (resume_step >= 0) {
    visit_training_log(path_, stages_, [&](const LogRow& row) {
      if (row.step < resume_step) contents += format_row(row) + "\n";
    });
  }
  write_file_atomically(path_, contents);
  out_.emplace(path_);
}

void TrainingLog::append(const LogRow& row) {
  OANET_CHECK(row.stages.size() == static_cast<std::size_t>(stages_), "log row of step ",
              row.step, " has ", row.stages.size(), " stages, the log ", stages_);
  out_->append(format_row(row) + "\n");
}

}  // namespace oanet
