// JSON rendering of library results for the command-line tool.
#pragma once

#include "hqd/mesh_io.h"
#include "hqd/natural_coords.h"
#include "hqd/pipeline.h"

#include <nlohmann/json.hpp>

#include <string>

namespace hqd::cli {

nlohmann::json mesh_report_json(const MeshReport& r);
nlohmann::json foliate_report_json(const TriMesh& mesh, const MeshReport& report, const FoliateResult& r,
                                   const std::string& diffusion);
nlohmann::json foliation_values_json(const FoliateResult& r);
nlohmann::json uv_report_json(const NaturalCoordsResult& nc, const std::string& v_method);

}  // namespace hqd::cli
