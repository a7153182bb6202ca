// The protocol vocabulary's name tables: every value round-trips through its word and its wire
// number, unknown words and numbers are refused, and parse_enum says where and what.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "vigil/protocol/parse_enum.hpp"
#include "vigil/protocol/vocabulary.hpp"

namespace vigil::protocol {
namespace {

template <typename E>
void expect_table_round_trips() {
  std::set<std::string> words;
  for (std::size_t i = 0; i < kEnumCount<E>; ++i) {
    const auto v = from_raw<E>(i);
    ASSERT_TRUE(v.has_value()) << EnumTable<E>::kWhat << " " << i;
    EXPECT_EQ(to_raw(*v), i);
    const std::string word = to_string(*v);
    EXPECT_NE(word, kInvalidName);
    EXPECT_TRUE(words.insert(word).second) << "duplicate word " << word;
    EXPECT_EQ(from_string<E>(word), v);
    const auto parsed = parse_enum<E>(word, "here");
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, *v);
  }
  EXPECT_FALSE(from_raw<E>(kEnumCount<E>).has_value());
  EXPECT_FALSE(from_raw<E>(255).has_value());
  EXPECT_STREQ(to_string(static_cast<E>(kEnumCount<E>)), kInvalidName);
  EXPECT_FALSE(from_string<E>("").has_value());
  EXPECT_FALSE(from_string<E>(kInvalidName).has_value());
}

TEST(Protocol, EveryTableRoundTrips) {
  expect_table_round_trips<Mode>();
  expect_table_round_trips<MoveType>();
  expect_table_round_trips<Supervision>();
  expect_table_round_trips<StopReason>();
  expect_table_round_trips<RequestKind>();
  expect_table_round_trips<AckCode>();
}

// The words are what reports, traces and the viewer have always written: pinned.
TEST(Protocol, WordsArePinned) {
  EXPECT_STREQ(to_string(Mode::Manual), "manual");
  EXPECT_STREQ(to_string(MoveType::Linear), "linear");
  EXPECT_STREQ(to_string(Supervision::Late), "late");
  EXPECT_STREQ(to_string(StopReason::HeartbeatLost), "heartbeat_lost");
  EXPECT_STREQ(to_string(StopReason::ProgramError), "program_error");
  EXPECT_STREQ(to_string(RequestKind::PendantFeedback), "pendant_feedback");
  EXPECT_STREQ(to_string(AckCode::RejectedWorkspace), "rejected_workspace");
}

// The wire numbering (common/wire/idl/vigil.idl carries these as octets) is pinned.
TEST(Protocol, WireNumbersArePinned) {
  EXPECT_EQ(to_raw(Mode::Auto), 1);
  EXPECT_EQ(to_raw(MoveType::Delay), 3);
  EXPECT_EQ(to_raw(Supervision::Lost), 4);
  EXPECT_EQ(to_raw(StopReason::ProgramError), 7);
  EXPECT_EQ(to_raw(RequestKind::Motion), 4);
  EXPECT_EQ(to_raw(AckCode::RejectedWorkspace), 9);
  EXPECT_EQ(kEnumCount<StopReason>, 8u);
  EXPECT_EQ(kEnumCount<AckCode>, 10u);
}

TEST(Protocol, ParseEnumNamesWhereAndTheAcceptedWords) {
  const auto r = parse_enum<Supervision>("LATE", "trace.csv: data row 3, column 'supervision'");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ProtocolError::UnknownName);
  EXPECT_EQ(r.error().message,
            "trace.csv: data row 3, column 'supervision': 'LATE' is not a supervision "
            "(one of: off, waiting, ok, late, lost)");
  EXPECT_STREQ(to_string(ProtocolError::UnknownName), "unknown_name");
}

// The tables are usable at compile time (the firmware's step code may use them).
static_assert(from_string<StopReason>("estop_host") == StopReason::EStopHost);
static_assert(!from_raw<Mode>(2).has_value());
static_assert(to_string(AckCode::RejectedStale)[0] == 'r');

}  // namespace
}  // namespace vigil::protocol
