#pragma once
/// Semantic checks of a SceneSpec (values, references, geometry, limits). Shared by parse_scene()
/// and compile(), so a scene from JSON and a live edit are validated by the same rules.
#include <vector>

#include "hooke/scene.hpp"

namespace hooke::detail {

std::vector<Issue> check_spec(const SceneSpec& spec, const Limits& limits);

}  // namespace hooke::detail
