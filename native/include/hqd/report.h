// hqd/report.h -- JSON rendering of the library's results: the reports of the command-line tool
// (`--report`) and the Python module's `report` dict share this one format (the tool adds "ok",
// true, and writes {"ok": false, "error": ...} for a run that fails; the module raises instead).
#pragma once

#include "hqd/mesh_io.h"
#include "hqd/natural_coords.h"
#include "hqd/parameterize.h"
#include "hqd/pipeline.h"

#include <nlohmann/json.hpp>

#include <string>

namespace hqd {

nlohmann::json mesh_report_json(const MeshReport& r);
nlohmann::json foliate_report_json(const TriMesh& mesh, const MeshReport& report, const FoliateResult& r,
                                   const std::string& diffusion);
nlohmann::json foliation_values_json(const FoliateResult& r);
nlohmann::json uv_report_json(const NaturalCoordsResult& nc, const std::string& v_method);
/// The foliation report plus "uv" (the natural coordinates' metrics and zeros) and "loops_source".
nlohmann::json parameterize_report_json(const TriMesh& mesh, const ParameterizeResult& r, const ParameterizeOptions& o);
const char* diffusion_method_name(DiffusionMethod m);
const char* v_method_name(VMethod m);

}  // namespace hqd
