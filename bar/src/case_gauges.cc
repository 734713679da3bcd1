#include "kolsky/bar/case_gauges.h"

#include <cmath>

#include "kolsky/data/error.h"

namespace kolsky::bar {
namespace {

std::string where(const data::CaseReader& reader, const std::string& dataset) {
  return reader.path().string() + ": " + dataset;
}

// A 1-D dataset (an n x 1 or 1 x n array is accepted as 1-D) with the given unit.
std::vector<double> read_channel(const data::CaseReader& reader, const std::string& dataset,
                                 const std::string& unit) {
  if (!reader.exists(dataset))
    throw data::CaseFileError(reader.path().string() + ": no dataset " + dataset);
  // CaseReader::read_vector flattens any shape; read_matrix succeeds only for 2-D datasets.
  bool two_d = false;
  data::RowMatrixXd m;
  try {
    m = reader.read_matrix(dataset);
    two_d = true;
  } catch (const data::CaseFileError&) {
  }
  if (two_d && m.rows() > 1 && m.cols() > 1)
    throw data::CaseFileError(where(reader, dataset) + " is " + std::to_string(m.rows()) + " x " +
                              std::to_string(m.cols()) + "; a gauge channel must be 1-D");
  if (!reader.has_attribute(dataset, "unit"))
    throw data::CaseFileError(where(reader, dataset) + " has no 'unit' attribute (expected '" +
                              unit + "')");
  const std::string found = reader.unit(dataset);
  if (found != unit)
    throw data::CaseFileError(where(reader, dataset) + " has unit '" + found + "', expected '" +
                              unit + "'");
  std::vector<double> v = reader.read_vector(dataset);
  for (std::size_t k = 0; k < v.size(); ++k)
    if (!std::isfinite(v[k]))
      throw data::CaseFileError(where(reader, dataset) + " holds a non-finite value at index " +
                                std::to_string(k));
  return v;
}

}  // namespace

CaseGaugeSource parse_case_gauge_source(const std::string& name, const std::string& key) {
  if (name == "experiment") return CaseGaugeSource::experiment;
  if (name == "synthetic") return CaseGaugeSource::synthetic;
  if (name == "simulation") return CaseGaugeSource::simulation;
  throw data::InputError("", 0, key,
                         key + " '" + name + "': expected experiment, synthetic or simulation");
}

const char* case_gauge_source_name(CaseGaugeSource source) {
  switch (source) {
    case CaseGaugeSource::experiment:
      return "experiment";
    case CaseGaugeSource::synthetic:
      return "synthetic";
    case CaseGaugeSource::simulation:
      return "simulation";
  }
  return "experiment";
}

CaseGaugeLayout case_gauge_layout(CaseGaugeSource source) {
  switch (source) {
    case CaseGaugeSource::experiment:
      return {"/experiment/gauges", "time_s", "incident_strain", "transmitted_strain"};
    case CaseGaugeSource::synthetic:
      return {"/experiment/synthetic", "gauge_time", "incident_gauge", "transmitted_gauge"};
    case CaseGaugeSource::simulation:
      return {"/simulation/gauges", "time", "incident", "transmitted"};
  }
  return {};
}

CaseGaugeRecord read_case_gauges(const data::CaseReader& reader, CaseGaugeSource source) {
  const CaseGaugeLayout l = case_gauge_layout(source);
  if (!reader.exists(l.group)) {
    const char* writer = source == CaseGaugeSource::experiment  ? "kolsky pulses from a record"
                         : source == CaseGaugeSource::synthetic ? "kolsky synth"
                                                                : "kolsky simulate";
    std::string msg = reader.path().string();
    msg += ": no group ";
    msg += l.group;
    msg += " (--gauges-from ";
    msg += case_gauge_source_name(source);
    msg += "; written by ";
    msg += writer;
    msg += ")";
    throw data::CaseFileError(msg);
  }
  const std::string tp = l.group + "/" + l.time, ip = l.group + "/" + l.incident,
                    sp = l.group + "/" + l.transmitted;
  CaseGaugeRecord r;
  r.group = l.group;
  const std::vector<double> time = read_channel(reader, tp, "s");
  r.strains.incident = read_channel(reader, ip, "1");
  r.strains.transmitted = read_channel(reader, sp, "1");
  for (const auto& [path, v] :
       {std::pair{&ip, &r.strains.incident}, std::pair{&sp, &r.strains.transmitted}})
    if (v->size() != time.size())
      throw data::CaseFileError(where(reader, *path) + " has " + std::to_string(v->size()) +
                                " samples but " + tp + " has " + std::to_string(time.size()));
  if (time.size() < kMinCaseGaugeSamples)
    throw data::CaseFileError(where(reader, tp) + " has " + std::to_string(time.size()) +
                              " samples; at least " + std::to_string(kMinCaseGaugeSamples) +
                              " are needed");
  const double n1 = static_cast<double>(time.size() - 1);
  const double dt = (time.back() - time.front()) / n1;
  if (!(dt > 0.0)) throw data::CaseFileError(where(reader, tp) + " does not increase");
  for (std::size_t k = 0; k < time.size(); ++k) {
    const double expected = time.front() + static_cast<double>(k) * dt;
    if (std::abs(time[k] - expected) > kUniformTimeTolerance * dt)
      throw data::CaseFileError(where(reader, tp) + " is not a uniform time base (sample " +
                                std::to_string(k) + " at " + std::to_string(time[k]) +
                                " s, expected " + std::to_string(expected) + " s)");
  }
  r.strains.start_s = time.front();
  r.strains.dt_s = dt;
  r.info.sources = {reader.path().string() + " : " + ip, reader.path().string() + " : " + sp};
  r.info.signal_unit = "1";
  r.info.time_s = time;
  r.info.incident_signal = r.strains.incident;
  r.info.transmitted_signal = r.strains.transmitted;
  return r;
}

}  // namespace kolsky::bar
