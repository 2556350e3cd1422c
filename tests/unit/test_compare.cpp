// `ncp compare --policies`: the list's items, their run directories' names, and bad lists
// refused (the command end to end: cli/test_cli_compare.cpp).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "ncp/error.hpp"
#include "ncp/report.hpp"
#include "test_support.hpp"

using ::testing::HasSubstr;
using ::testing::Not;

namespace ncp {
namespace {

using Source = report::PolicyItem::Source;

std::vector<std::string> labels(const std::vector<report::PolicyItem>& items) {
  std::vector<std::string> out;
  for (const auto& item : items) out.push_back(item.label);
  return out;
}

TEST(Compare, ParsesPolicyListsWithMultiLayerMlps) {
  const auto items = report::parse_policy_list("circuit,circuit:random,mlp:32,32,lstm:8");
  ASSERT_EQ(items.size(), 4u);
  EXPECT_EQ(labels(items),
            (std::vector<std::string>{"circuit", "circuit-random", "mlp-32-32", "lstm-8"}));
  EXPECT_EQ(items[0].source, Source::task_circuit);
  EXPECT_EQ(items[1].source, Source::random_circuit);
  EXPECT_EQ(items[2].source, Source::network);
  EXPECT_EQ(items[2].text, "mlp:32,32");
  EXPECT_EQ(items[2].network, (NetworkSpec{NetworkKind::mlp, {32, 32}}));
  EXPECT_EQ(items[3].network, (NetworkSpec{NetworkKind::lstm, {8}}));
}

TEST(Compare, ParsesTheDefaultListAndNamedCircuits) {
  EXPECT_EQ(labels(report::parse_policy_list(report::kDefaultPolicies)),
            (std::vector<std::string>{"circuit", "circuit-random", "circuit-ncp", "mlp-8", "mlp-32",
                                      "lstm-8"}));
  const auto items = report::parse_policy_list("circuit:tw,circuit:ncp,mlp,mlp:4,8,2");
  EXPECT_EQ(labels(items),
            (std::vector<std::string>{"circuit-tw", "circuit-ncp", "mlp", "mlp-4-8-2"}));
  EXPECT_EQ(items[0].source, Source::named_circuit);
  EXPECT_EQ(items[0].circuit, "tw");
  EXPECT_EQ(items[1].source, Source::ncp_wiring);
  EXPECT_TRUE(items[2].network.hidden.empty());  // a linear map
  // A circuit file's path becomes one directory name, never a path below the comparison's.
  EXPECT_EQ(report::parse_policy_list("circuit:../x/best.ncp")[0].label, "circuit-..-x-best.ncp");
}

TEST(Compare, RefusesBadItemsNamingTheOption) {
  for (const char* list :
       {"", "foo", "mlp:0", "mlp:4,mlp:4", "mlp:4,mlp:04", "circuit,,mlp:4", "8,mlp:4", "lstm:8,8",
        "lstm", "circuit:", "mlp:4,x", "circuit,circuit"}) {
    const auto message = test::error_of([&] { report::parse_policy_list(list); });
    EXPECT_THAT(message, HasSubstr("--policies")) << list;
  }
  EXPECT_THAT(test::error_of([] { report::parse_policy_list("foo"); }),
              HasSubstr("item 'foo': not a policy; accepted: circuit"));
  EXPECT_THAT(test::error_of([] { report::parse_policy_list("mlp:0"); }), HasSubstr("'mlp:0'"));
  EXPECT_THAT(test::error_of([] { report::parse_policy_list("mlp:4,mlp:4"); }),
              HasSubstr("same policy (run directory mlp-4)"));
  EXPECT_THAT(test::error_of([] { report::parse_policy_list("lstm:8,8"); }),
              HasSubstr("a size with no mlp:H before it"));
}

// The averages over training skip estimates that early rejection stopped; the table says so.
TEST(Compare, TheTableSaysWhatTheAveragesOverTrainingAreOver) {
  report::Comparison c;
  c.task = "parking";
  c.rows.resize(2);
  c.rows[0].label = "circuit";
  c.rows[0].complete_estimates = 0.25;
  c.rows[1].label = "mlp-8";
  EXPECT_THAT(report::comparison_markdown(c),
              HasSubstr("over the objective estimates that ran to the end (early rejection "
                        "stopped the others): circuit 25%."));
  c.rows[0].complete_estimates = 1;
  EXPECT_THAT(report::comparison_markdown(c), Not(HasSubstr("ran to the end")));
}

}  // namespace
}  // namespace ncp
