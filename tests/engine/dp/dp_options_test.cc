// Copyright 2026 The hevsize Authors.
//
// DpOptions and ValidateDpOptions (engine/dp/dp_options.h): the defaults are
// valid, every field's range is enforced at and beyond its bounds, and the
// message names "DpOptions::<field>".
#include "engine/dp/dp_options.h"

#include <cmath>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/test_support.h"

namespace hevsize::engine {
namespace {

using ::hevsize::testing::StatusIs;

using ::testing::HasSubstr;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

void ExpectInvalid(const DpOptions& o, const std::string& field) {
  const Status s = ValidateDpOptions(o);
  EXPECT_THAT(s, StatusIs(StatusCode::kInvalidArgument)) << field << ": " << s.ToString();
  EXPECT_THAT(s.message(), HasSubstr("DpOptions::" + field)) << s.ToString();
}

TEST(DpOptionsTest, DefaultsAreDocumentedAndValid) {
  const DpOptions o;
  EXPECT_EQ(o.soc_step, 0.0025);  // 161 nodes over [0.4, 0.8]
  EXPECT_EQ(o.torque_controls, 11);
  EXPECT_EQ(o.shift_penalty_g, 0.5);
  EXPECT_EQ(o.threads, 1);
  EXPECT_EQ(o.boundary, DpBoundaryMethod::kLevelSet);
  EXPECT_EQ(o.min_span_cells, 16);  // the span refinement on
  EXPECT_TRUE(ValidateDpOptions(o).ok()) << ValidateDpOptions(o).ToString();
}

TEST(DpOptionsTest, BoundsThemselvesAreValid) {
  DpOptions o;
  o.soc_step = 0.1;
  o.torque_controls = 2;
  o.shift_penalty_g = 0;
  o.threads = 256;
  EXPECT_TRUE(ValidateDpOptions(o).ok());
  o.soc_step = 1e-6;
  o.torque_controls = 1001;
  o.shift_penalty_g = 1000;
  o.threads = 1;
  o.boundary = DpBoundaryMethod::kNaive;
  EXPECT_TRUE(ValidateDpOptions(o).ok());
}

TEST(DpOptionsTest, SocStep) {
  for (double bad : {0.0, -0.0025, kNaN, 0.1000001, 0.2, kInf, -kInf}) {
    DpOptions o;
    o.soc_step = bad;
    SCOPED_TRACE(bad);
    ExpectInvalid(o, "soc_step");
  }
  DpOptions o;
  o.soc_step = 0;
  // The documented message form.
  EXPECT_EQ(ValidateDpOptions(o).message(), "DpOptions::soc_step = 0 violates 0 < soc_step <= 0.1");
}

TEST(DpOptionsTest, TorqueControls) {
  for (int bad : {1, 0, -5, 1002, 100000}) {
    DpOptions o;
    o.torque_controls = bad;
    SCOPED_TRACE(bad);
    ExpectInvalid(o, "torque_controls");
  }
}

TEST(DpOptionsTest, ShiftPenalty) {
  for (double bad : {-1.0, -1e-12, kNaN, kInf, 1000.5}) {
    DpOptions o;
    o.shift_penalty_g = bad;
    SCOPED_TRACE(bad);
    ExpectInvalid(o, "shift_penalty_g");
  }
}

TEST(DpOptionsTest, Threads) {
  for (int bad : {0, -1, 257}) {
    DpOptions o;
    o.threads = bad;
    SCOPED_TRACE(bad);
    ExpectInvalid(o, "threads");
  }
}

TEST(DpOptionsTest, BoundaryEnumOutOfRange) {
  for (int bad : {2, -1, 42}) {
    DpOptions o;
    o.boundary = static_cast<DpBoundaryMethod>(bad);
    SCOPED_TRACE(bad);
    ExpectInvalid(o, "boundary");
  }
}

TEST(DpOptionsTest, FirstBadFieldIsReported) {
  DpOptions o;
  o.torque_controls = 0;
  o.threads = 0;
  ExpectInvalid(o, "torque_controls");
}

TEST(DpOptionsTest, BoundaryNames) {
  EXPECT_STREQ(DpBoundaryMethodName(DpBoundaryMethod::kLevelSet), "level-set");
  EXPECT_STREQ(DpBoundaryMethodName(DpBoundaryMethod::kNaive), "naive");
}

// ------------------------------------------------------------ field visitor

// The number of fields of an aggregate: the largest N for which T{a_1..a_N}
// compiles (as in model_parameters_test.cc). A field added to DpOptions
// changes it, and the guard fails until VisitFields lists the field too.
struct AnyField {
  template <class T>
  operator T() const;  // declared only: used in unevaluated contexts
};
template <class T, class... A>
constexpr int AggregateFieldCount() {
  if constexpr (requires { T{A{}..., AnyField{}}; }) {
    return AggregateFieldCount<T, A..., AnyField>();
  } else {
    return static_cast<int>(sizeof...(A));
  }
}

TEST(DpOptionsVisitFieldsTest, FieldCountGuardAndOrder) {
  static_assert(AggregateFieldCount<DpOptions>() == 8);  // hand-counted
  const DpOptions o;
  std::vector<std::string> names;
  VisitFields(o, [&](std::string_view name, const auto&, const DpOptionRange&) { names.emplace_back(name); });
  EXPECT_EQ(static_cast<int>(names.size()), AggregateFieldCount<DpOptions>());
  EXPECT_EQ(names, (std::vector<std::string>{"soc_step", "torque_controls", "shift_penalty_g", "threads", "boundary",
                                              "error_estimate", "min_span_cells", "pack_wear_g_per_kwh"}));
}

TEST(DpOptionsVisitFieldsTest, OnlyThreadsLeavesResultsAlone) {
  const DpOptions o;
  VisitFields(o, [](std::string_view name, const auto&, const DpOptionRange& r) {
    EXPECT_EQ(r.affects_result, name != "threads") << name;
  });
}

TEST(DpOptionsVisitFieldsTest, EveryNumericRangeIsEnforcedAtAndBeyondItsEnds) {
  int checked = 0;
  for (int index : {0, 1, 2, 3, 6, 7}) {  // the numeric fields (not boundary, error_estimate)
    for (int end = 0; end < 2; ++end) {
      for (bool beyond : {false, true}) {
        DpOptions o;
        std::string name;
        bool expect_ok = true;
        int i = 0;
        VisitFields(o, [&](std::string_view field_name, auto& field, const DpOptionRange& r) {
          if (i++ != index) return;
          name = std::string(field_name);
          using T = std::remove_reference_t<decltype(field)>;
          if constexpr (std::is_same_v<T, double>) {
            const double at = end == 0 ? r.lo : r.hi;
            field = beyond ? std::nextafter(at, end == 0 ? -kInf : kInf) : at;
            expect_ok = !beyond && !(end == 0 && r.lo_open);
          } else if constexpr (std::is_same_v<T, int>) {
            const int at = static_cast<int>(end == 0 ? r.lo : r.hi);
            field = beyond ? at + (end == 0 ? -1 : 1) : at;
            expect_ok = !beyond && !(end == 0 && r.lo_open);
          }
        });
        SCOPED_TRACE(name + (end == 0 ? " lo" : " hi") + (beyond ? " beyond" : ""));
        if (expect_ok) {
          EXPECT_TRUE(ValidateDpOptions(o).ok()) << ValidateDpOptions(o).ToString();
        } else {
          ExpectInvalid(o, name);
        }
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 24);
}

TEST(DpOptionsVisitFieldsTest, MessagesNameTheRange) {
  DpOptions o;
  o.torque_controls = 1;
  EXPECT_EQ(ValidateDpOptions(o).message(), "DpOptions::torque_controls = 1 violates 2 <= torque_controls <= 1001");
  o = DpOptions{};
  o.shift_penalty_g = 1000.5;
  EXPECT_EQ(ValidateDpOptions(o).message(),
            "DpOptions::shift_penalty_g = 1000.5 violates 0 <= shift_penalty_g <= 1000");
  o = DpOptions{};
  o.threads = 257;
  EXPECT_EQ(ValidateDpOptions(o).message(), "DpOptions::threads = 257 violates 1 <= threads <= 256");
  o = DpOptions{};
  o.boundary = static_cast<DpBoundaryMethod>(2);
  EXPECT_EQ(ValidateDpOptions(o).message(), "DpOptions::boundary = 2 violates a DpBoundaryMethod value");
}

TEST(DpOptionsVisitFieldsTest, AFieldPrefixNamesTheFields) {
  DpOptions o;
  o.soc_step = 0.2;
  EXPECT_EQ(ValidateDpOptions(o, "spec.dp.").message(), "spec.dp.soc_step = 0.2 violates 0 < soc_step <= 0.1");
  o = DpOptions{};
  o.min_span_cells = 1001;
  EXPECT_EQ(ValidateDpOptions(o, "dp.").message(), "dp.min_span_cells = 1001 violates 0 <= min_span_cells <= 1000");
  o = DpOptions{};
  o.boundary = static_cast<DpBoundaryMethod>(3);
  EXPECT_EQ(ValidateDpOptions(o, "spec.dp.").message(), "spec.dp.boundary = 3 violates a DpBoundaryMethod value");
}

}  // namespace
}  // namespace hevsize::engine
