// Parse errors in the user's words (proto/json.h): the field named as the
// JSON spells it, the valid values or kinds listed, the nearest field
// suggested, a request's scene posted without its {"scene": ...} wrapper
// named as such. The parser's own wording (type URLs, TYPE_INT32, proto
// names) never reaches the user for these.
#include "json.h"

#include <gtest/gtest.h>

#include "fringe/v1/fringe.pb.h"

namespace fringe {
namespace {

std::string SceneError(const std::string& json) {
  v1::Scene scene;
  return v1::ParseJson(json, &scene);
}

TEST(JsonErrors, AnUnknownEnumValueListsTheValidOnes) {
  EXPECT_EQ(SceneError(R"({"method": "MAGIC"})"),
            R"(method must be "AUTO", "WDF", "FRESNEL", "ANGULAR_SPECTRUM", )"
            R"("RAYLEIGH_SOMMERFELD" or "FRAUNHOFER", got "MAGIC")");
  EXPECT_EQ(SceneError(R"({"output": "COLOUR"})"),
            R"(output must be "INTENSITY", "RGB" or "SPECTRAL", got "COLOUR")");
  v1::RenderRequest request;
  EXPECT_NE(v1::ParseJson(R"({"scene": {"method": "MAGIC"}})", &request)
                .find(R"(scene.method must be "AUTO")"),
            std::string::npos);
}

TEST(JsonErrors, NumbersOfTheWrongKindNameTheFieldAsWritten) {
  EXPECT_EQ(SceneError(R"({"sensor": {"pixelsX": 64.5}})"),
            "sensor.pixelsX must be an integer, got 64.5");
  EXPECT_EQ(SceneError(R"({"sensor": {"pixels_x": 64.5}})"),
            "sensor.pixelsX must be an integer, got 64.5");
  EXPECT_EQ(SceneError(R"({"sensor": {"pixelsX": -3000000000}})"),
            "sensor.pixelsX must be a 32-bit integer, got -3000000000 (out of its range)");
  EXPECT_EQ(SceneError(R"({"grating": {"slit": {"width": "wide"}}})"),
            R"(grating.slit.width must be a number, got "wide")");
}

TEST(JsonErrors, TwoGratingKindsAreNamedBoth) {
  EXPECT_EQ(SceneError(R"({"grating": {"slit": {"width": 1e-4},
                                      "rectAperture": {"width": 1e-4}}})"),
            "give one grating kind, got rectAperture and slit (one of rectAperture, "
            "circularAperture, slit, doubleSlit, pinholes, amplitudeGrating, phaseGrating, "
            "codedAperture or image)");
}

TEST(JsonErrors, AnUnknownFieldListsTheKindsOrFieldsAndTheNearest) {
  EXPECT_EQ(SceneError(R"({"grating": {"hexAperture": {"width": 1e-4}}})"),
            "grating has no field \"hexAperture\" (the kinds of grating: rectAperture, "
            "circularAperture, slit, doubleSlit, pinholes, amplitudeGrating, phaseGrating, "
            "codedAperture or image)");
  EXPECT_EQ(SceneError(R"({"grating": {"slit": {"widht": 1e-4}}})"),
            "grating.slit has no field \"widht\"; did you mean \"width\"? (its fields: width)");
  const std::string top = SceneError(R"({"distanse": 0.1})");
  EXPECT_EQ(top.rfind(R"(the top level has no field "distanse"; did you mean "distance"?)", 0), 0u)
      << top;
}

TEST(JsonErrors, ABareSceneInARequestIsToldToGoInsideScene) {
  v1::RenderRequest request;
  const std::string e =
      v1::ParseJson(R"({"grating": {"slit": {"width": 1e-4}}, "distance": 0.1})", &request);
  // (The parser names whichever field it met first.)
  EXPECT_TRUE(e == R"("grating" is a field of "scene", not of the request: the body is )"
                   R"({"scene": {...}, ...})" ||
              e == R"("distance" is a field of "scene", not of the request: the body is )"
                   R"({"scene": {...}, ...})")
      << e;
}

TEST(JsonErrors, AValueOfTheWrongShapeSaysWhichShape) {
  EXPECT_EQ(SceneError(R"({"grating": 5})"), "grating must be an object ({...}), got 5");
  EXPECT_EQ(SceneError(R"({"elements": [5]})"), "elements[0] must be an object ({...}), got 5");
  EXPECT_EQ(SceneError(R"({"distance": [1]})"), "distance takes one value, not a list");
  EXPECT_EQ(SceneError(R"({"elements": [{"lens": {"focalLength": "a"}}]})"),
            R"(elements[0].lens.focalLength must be a number, got "a")");
  EXPECT_EQ(SceneError(R"({"sensor": {"pixels-x": 1}})")
                .rfind(R"(sensor has no field "pixels-x"; did you mean "pixelsX"?)", 0),
            0u);
  v1::RenderRequest request;
  EXPECT_EQ(v1::ParseJson(R"({"scene": {}, "grating": {}})", &request),
            R"("grating" belongs inside "scene", beside its other fields)");
}

TEST(JsonErrors, SyntaxErrorsAndNonObjectsSaySo) {
  EXPECT_EQ(SceneError("[1, 2]"), "the top level must be a JSON object ({...})");
  const std::string cut = SceneError(R"({"distance": 0.1,)");
  EXPECT_EQ(cut.rfind("invalid JSON: ", 0), 0u) << cut;
  EXPECT_EQ(cut.find('\n'), std::string::npos) << cut;  // one line, no caret drawing
}

}  // namespace
}  // namespace fringe
