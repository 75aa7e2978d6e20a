#include "fringe/base/status.h"

#include <gtest/gtest.h>

namespace fringe {
namespace {

TEST(Status, CodesAreNumberedAsGrpc) {
  EXPECT_EQ(static_cast<int>(StatusCode::kInvalidArgument), 3);
  EXPECT_EQ(static_cast<int>(StatusCode::kResourceExhausted), 8);
  EXPECT_EQ(static_cast<int>(StatusCode::kFailedPrecondition), 9);
  EXPECT_EQ(static_cast<int>(StatusCode::kUnimplemented), 12);
  EXPECT_EQ(static_cast<int>(StatusCode::kDataLoss), 15);
  EXPECT_STREQ(StatusCodeName(StatusCode::kDeadlineExceeded), "DEADLINE_EXCEEDED");
}

TEST(Status, ToStringCarriesCodeAndMessage) {
  EXPECT_EQ(OkStatus().ToString(), "OK");
  EXPECT_EQ(InvalidArgumentError("sensor.pixelsX must be 1..16384, got 0").ToString(),
            "INVALID_ARGUMENT: sensor.pixelsX must be 1..16384, got 0");
}

StatusOr<int> Half(int v) {
  if (v % 2) return InvalidArgumentError("odd");
  return v / 2;
}

StatusOr<int> Quarter(int v) {
  FRINGE_ASSIGN_OR_RETURN(int h, Half(v));
  FRINGE_ASSIGN_OR_RETURN(int q, Half(h));
  return q;
}

TEST(StatusOr, PropagatesTheFirstError) {
  EXPECT_EQ(*Quarter(8), 2);
  const StatusOr<int> r = Quarter(6);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status(), InvalidArgumentError("odd"));
}

}  // namespace
}  // namespace fringe
