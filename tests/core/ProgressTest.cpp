// Progress: what its lines on stderr say, above all the last one (no "done" for work that did
// not finish).

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <functional>
#include <stdexcept>
#include <string>

#include "travex/core/Progress.hpp"

namespace travex {
namespace {

/// Everything `work` writes to stderr (fd 2, where Progress prints).
std::string stderrOf(const std::function<void()>& work) {
  std::fflush(stderr);
  std::FILE* capture = std::tmpfile();
  if (!capture) return "tmpfile failed";
  const int saved = ::dup(STDERR_FILENO);
  ::dup2(::fileno(capture), STDERR_FILENO);
  work();
  std::fflush(stderr);
  ::dup2(saved, STDERR_FILENO);
  ::close(saved);
  std::string text;
  std::rewind(capture);
  for (int c; (c = std::fgetc(capture)) != EOF;) text += static_cast<char>(c);
  std::fclose(capture);
  return text;
}

/// The text after the last '\r' (the line the terminal shows last).
std::string lastLine(const std::string& text) {
  const auto at = text.rfind('\r');
  return at == std::string::npos ? text : text.substr(at + 1);
}

TEST(Progress, FinishedWorkEndsWithDone) {
  const std::string err = stderrOf([] {
    Progress p("work", 10.0, true);
    p.update(3.0);
    p.finish();
  });
  EXPECT_NE(err.find("\rwork: 30%"), std::string::npos) << err;
  EXPECT_EQ(lastLine(err).rfind("work: done", 0), 0u) << err;
  EXPECT_EQ(err.back(), '\n');
}

TEST(Progress, WorkLeftByAnExceptionEndsStoppedNotDone) {
  // The destructor ended every bar with "done", so an error while mapping printed "mapping: done"
  // just before the error's own line.
  const std::string err = stderrOf([] {
    try {
      Progress p("work", 10.0, true);
      p.update(3.0);
      throw std::runtime_error("bad input");
    } catch (const std::runtime_error&) {
    }
  });
  EXPECT_EQ(err.find("done"), std::string::npos) << err;
  EXPECT_EQ(lastLine(err).rfind("work: stopped", 0), 0u) << err;
}

TEST(Progress, DisabledOrNeverUpdatedPrintsNothing) {
  EXPECT_EQ(stderrOf([] {
              Progress p("work", 10.0, false);
              p.update(3.0);
              p.finish();
            }),
            "");
  EXPECT_EQ(stderrOf([] {
              Progress p("work", 10.0, true);
              p.finish("stopped");
            }),
            "");
}

TEST(Progress, AnOutcomeEndsTheLineInsteadOfDone) {
  const std::string err = stderrOf([] {
    Progress p("runs", 5.0, true);
    p.update(5.0);
    p.finish("4 of 5 finished, 1 failed or skipped");
    p.finish();  // the line is ended: nothing more
  });
  EXPECT_EQ(err.find("done"), std::string::npos) << err;
  EXPECT_EQ(lastLine(err).rfind("runs: 4 of 5 finished, 1 failed or skipped", 0), 0u) << err;
  EXPECT_EQ(err.back(), '\n');
}

}  // namespace
}  // namespace travex
