// The fork-join of the paired search and the gap closer (src/core/fork_join.hpp).

#include "../../src/core/fork_join.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>

namespace kinoatlas {
namespace {

using detail::ForkJoin;

// Both tasks run, `here` on the caller and `there` on one other thread,
// and all they wrote is seen when run returns: many hand-overs in a row.
TEST(ForkJoin, RunsOneTaskHereAndOneOnTheHelper) {
  ForkJoin fork_join(true);
  ASSERT_TRUE(fork_join.concurrent());
  const std::thread::id caller = std::this_thread::get_id();
  std::thread::id helper;
  long here = 0, there = 0;
  bool helper_is_one_thread = true;
  for (int i = 0; i < 20000; ++i) {
    fork_join.run([&] { here += i; },
                  [&] {
                    if (i == 0) helper = std::this_thread::get_id();
                    helper_is_one_thread = helper_is_one_thread && helper == std::this_thread::get_id();
                    there += 2 * i;
                  });
    ASSERT_EQ(there, 2 * here) << i;  // the helper's writes are visible after each run
  }
  EXPECT_NE(helper, caller);
  EXPECT_TRUE(helper_is_one_thread);
  EXPECT_EQ(here, 20000L * 19999 / 2);
}

TEST(ForkJoin, WithoutAHelperRunsBothHereInOrder) {
  ForkJoin fork_join(false);
  EXPECT_FALSE(fork_join.concurrent());
  const std::thread::id caller = std::this_thread::get_id();
  std::string order;
  fork_join.run(
      [&] {
        order += "here ";
        EXPECT_EQ(std::this_thread::get_id(), caller);
      },
      [&] {
        order += "there";
        EXPECT_EQ(std::this_thread::get_id(), caller);
      });
  EXPECT_EQ(order, "here there");
}

// An exception on either side comes out of run once both tasks are done
// (nothing the other refers to may go while it runs), and the fork-join
// still works afterwards.
TEST(ForkJoin, AnExceptionOnEitherSideIsRethrownOnceBothAreDone) {
  for (bool concurrent : {true, false}) {
    ForkJoin fork_join(concurrent);
    bool other_done = false;
    const auto slow = [&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      other_done = true;
    };
    EXPECT_THROW(fork_join.run([] { throw std::runtime_error("here"); }, slow), std::runtime_error);
    EXPECT_TRUE(other_done);
    other_done = false;
    try {
      fork_join.run(slow, [] { throw std::logic_error("there"); });
      ADD_FAILURE() << "no exception";
    } catch (const std::logic_error& e) {
      EXPECT_STREQ(e.what(), "there");
    }
    EXPECT_TRUE(other_done);
    int a = 0, b = 0;
    fork_join.run([&] { a = 1; }, [&] { b = 2; });
    EXPECT_EQ(a + b, 3);
  }
}

}  // namespace
}  // namespace kinoatlas
