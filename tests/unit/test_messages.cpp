// Every error is one line of printable text, and names that the file formats cannot carry are
// refused where they enter (issue 15, item 10).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "ncp/circuit.hpp"
#include "ncp/circuit_io.hpp"
#include "ncp/error.hpp"
#include "ncp/report.hpp"
#include "ncp/task.hpp"
#include "test_support.hpp"

using ::testing::HasSubstr;

namespace ncp {
namespace {

using test::error_of;

bool one_printable_line(const std::string& message) {
  for (const unsigned char c : message)
    if (c < 0x20 || c == 0x7f) return false;
  return true;
}

TEST(Messages, OneLineEscapesControlBytesAndInvalidUtf8) {
  EXPECT_EQ(detail::one_line("a\nb\tc\r\x01\x7f"), "a\\nb\\tc\\r\\x01\\x7f");
  EXPECT_EQ(detail::one_line("\xff\xc3"), "\\xff\\xc3");           // not UTF-8
  EXPECT_EQ(detail::one_line("\xc2\x85"), "\\xc2\\x85");           // U+0085, a control character
  EXPECT_EQ(detail::one_line("\xed\xa0\x80"), "\\xed\\xa0\\x80");  // a surrogate
  EXPECT_EQ(detail::one_line("\xc0\xaf"), "\\xc0\\xaf");           // overlong '/'
  EXPECT_EQ(detail::one_line("\xc2\xb5V and \xe2\x88\x86t"), "\xc2\xb5V and \xe2\x88\x86t");
  const std::string once = detail::one_line("x\n\xff");
  EXPECT_EQ(detail::one_line(once), once);
  EXPECT_EQ(Error("two\nlines").what(), std::string("two\\nlines"));
}

// Binary garbage in a file is quoted escaped, never echoed raw to the terminal.
TEST(Messages, BinaryGarbageInAFileIsEscaped) {
  const auto ncp = error_of([] { parse_ncp("ncp-circuit 1\n\x1b[2J\xff\xfe x\n", "g.ncp"); });
  EXPECT_EQ(ncp, "g.ncp:2: unknown statement '\\x1b[2J\\xff\\xfe'");
  const auto bnn =
      error_of([] { parse_bnn(std::string("size 2\n\x01\x02\x00 1\n", 12), "g.bnn"); });
  EXPECT_EQ(bnn, "g.bnn:2: unknown statement '\\x01\\x02\\x00'");
  EXPECT_TRUE(one_printable_line(error_of([] { parse_task("x = \"\x07\"\n\x01", "g.toml"); })));
}

// toml++'s own messages can span lines; ncp's are FILE:LINE:COL: message.
TEST(Messages, TomlSyntaxErrorsAreOneLineWithLineAndColumn) {
  const auto message = error_of([] { parse_task("name = 'x'\nenvironment = [\n", "t.toml"); });
  EXPECT_TRUE(message.starts_with("t.toml:2:")) << message;
  EXPECT_TRUE(one_printable_line(message)) << message;
  const auto column = error_of([] { parse_task("name = 'x'\nhorizon = 1 2\n", "t.toml"); });
  EXPECT_TRUE(column.starts_with("t.toml:2:13: ")) << column;
  for (const std::string bad : {"a = \"unterminated\n", "[[x]\n", "a = 1\na = 2\n", "a = {b = 1,}",
                                "a = 1979-05-27T07:32:00Zz", "a = \"\\q\""}) {
    const auto m = error_of([&] { parse_task(bad, "t.toml"); });
    EXPECT_TRUE(one_printable_line(m)) << m;
    EXPECT_TRUE(m.starts_with("t.toml:")) << m;
  }
}

// A neuron named "D,VA" wrote a trace CSV with one column too many, which could not be read
// back; names with spaces, quotes or control characters broke .ncp files.
TEST(NeuronNames, NamesTheFormatsCannotCarryAreRefused) {
  for (const std::string& bad :
       std::vector<std::string>{"D,VA", "A B", "\"Q\"", "it's", "tab\there", "new\nline", "#1",
                                "x=y", "semi;colon", "back\\slash", std::string(65, 'N'), ""}) {
    Circuit c;
    Neuron n;
    n.name = bad;
    const auto message = error_of([&] { c.add_neuron(n); });
    EXPECT_NE(message, "no error") << bad;
    EXPECT_TRUE(one_printable_line(message)) << message;
    EXPECT_FALSE(is_valid_neuron_name(bad)) << bad;
  }
  for (const std::string& good :
       std::vector<std::string>{"AVA", "N12", "motor_left", "x-1", "A.B", "L[0]", "v+", "a/b",
                                "n@2", std::string(64, 'N')}) {
    Circuit c;
    Neuron n;
    n.name = good;
    EXPECT_NO_THROW(c.add_neuron(n)) << good;
  }
  Circuit c;
  c.add_neuron({"A", Role::inter, 0.05, 1, -70, {}});
  EXPECT_THAT(error_of([&] { c.rename_neuron(0, "D,VA"); }), HasSubstr("neuron name 'D,VA'"));
  EXPECT_EQ(error_of([] { parse_ncp("ncp-circuit 1\nneuron \"A\" inter\n", "q.ncp"); }),
            "q.ncp:2: neuron name '\"A\"' cannot be written to circuit and trace files: use "
            "letters, digits and _ - . : + ( ) [ ] / @ only");
}

TEST(NeuronNames, ACircuitNameThatCannotBeReadBackIsRefused) {
  Circuit c = load_circuit("tw");
  c.name = "two words";
  EXPECT_THAT(error_of([&] { format_ncp(c); }),
              HasSubstr("circuit name 'two words' cannot be written"));
  c.name = "tw#2";
  EXPECT_NE(error_of([&] { format_ncp(c); }), "no error");
}

// A trace header naming a column that no circuit can have, or the same neuron twice.
TEST(NeuronNames, TraceColumnsMustBeValidDistinctNames) {
  const std::string row = "1,0,0,0,0,-70,-70\n";
  EXPECT_EQ(error_of([&] {
              report::parse_trace("step,obs0,action0,reward,training_reward,A B,C\n" + row,
                                  "t.csv");
            }).substr(0, 38),
            "t.csv:1: column 6: neuron name 'A B' c");
  EXPECT_EQ(error_of([&] {
              report::parse_trace("step,obs0,action0,reward,training_reward,A,A\n" + row, "t.csv");
            }),
            "t.csv:1: column 7: neuron 'A' appears twice");
  EXPECT_THAT(error_of([&] {
                report::parse_trace("step,obs0,action0,reward,training_reward,A,\n" + row, "t.csv");
              }),
              HasSubstr("a neuron needs a name"));
  EXPECT_NO_THROW(
      report::parse_trace("step,obs0,action0,reward,training_reward,A,B\n" + row, "t.csv"));
}

// Circuit::add_neuron / add_synapse (and so Python's Circuit) refuse values no circuit file
// could hold: nan, inf, negative weights, non-positive cm or sigma.
TEST(CircuitValues, AddRefusesNonFiniteAndNegativeValues) {
  const auto circuit = [] {
    Circuit c;
    c.add_neuron({"S", Role::sensory, 0.05, 1, -70, {}});
    c.add_neuron({"M", Role::motor, 0.05, 1, -70, {}});
    return c;
  };
  const double nan = std::nan("");
  const double inf = HUGE_VAL;
  for (const double w : {nan, inf, -inf, -0.5}) {
    Circuit c = circuit();
    const auto message = error_of([&] { c.add_synapse({0, 1, SynapseKind::excitatory, w, 0.1}); });
    EXPECT_THAT(message, HasSubstr("weight of synapse S -> M")) << w << message;
    EXPECT_EQ(c.synapses().size(), 0u);
    EXPECT_NE(error_of([&] {
                c.add_synapse({0, 1, SynapseKind::gap_junction, w, 0.1});
              }),
              "no error");
  }
  for (const double sigma : {nan, inf, 0.0, -0.1}) {
    Circuit c = circuit();
    EXPECT_THAT(error_of([&] {
                  c.add_synapse({0, 1, SynapseKind::inhibitory, 1, sigma});
                }),
                HasSubstr("sigma of synapse S -> M"));
  }
  Circuit c = circuit();
  EXPECT_NO_THROW(c.add_synapse({0, 1, SynapseKind::excitatory, 0.0, 0.1}));
  for (const auto& [field, value] :
       std::initializer_list<std::pair<double Neuron::*, double>>{{&Neuron::cm, 0.0},
                                                                  {&Neuron::cm, nan},
                                                                  {&Neuron::gleak, -1.0},
                                                                  {&Neuron::gleak, inf},
                                                                  {&Neuron::vleak, nan},
                                                                  {&Neuron::vleak, -inf}}) {
    Neuron n{"X", Role::inter, 0.05, 1, -70, {}};
    n.*field = value;
    EXPECT_THAT(error_of([&] { c.add_neuron(n); }), HasSubstr("of X is")) << value;
  }
}

}  // namespace
}  // namespace ncp
