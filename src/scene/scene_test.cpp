#include "scene/scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/error.h"

namespace rowtrace {
namespace {

std::string ValidationError(const Scene& s) {
  try {
    s.Validate();
  } catch (const InputError& e) {
    return e.what();
  }
  return "valid";
}

// The first number that is not finite is named by its path through the scene.
TEST(SceneValidate, NamesTheFirstNumberThatIsNotFinite) {
  Scene s;
  s.name = "t";
  s.AddMaterial(Material{});
  for (int i = 0; i < 3; ++i) s.spheres.push_back(Sphere{{static_cast<float>(i), 0, 5}, 1, 0});
  EXPECT_EQ(ValidationError(s), "valid");
  s.spheres[2].center.y = std::nanf("");
  EXPECT_EQ(ValidationError(s), "scene 't': spheres[2].center is not finite");
  s.spheres[2].center.y = 0;
  s.materials[0].ambient = INFINITY;
  EXPECT_EQ(ValidationError(s), "scene 't': materials[0].ambient is not finite");
  s.materials[0].ambient = 0.1f;
  s.spheres[1].material = 4;
  EXPECT_EQ(ValidationError(s), "scene 't': sphere 1 material out of range");
}

}  // namespace
}  // namespace rowtrace
