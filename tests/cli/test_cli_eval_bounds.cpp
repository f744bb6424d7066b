// test_cli_eval_bounds.cpp — `flowstep eval`'s options that size work are bounded, refused before any
// model or clip is read, with the range named, on one line.
#include "tests/cli_run.h"

#include <catch2/catch.hpp>

TEST_CASE("cli eval: options that size work are refused out of range, naming it", "[cli][eval]") {
  const std::string base = "eval --models none --data none --split none -o none";
  for (const auto& [option, range] :
       std::vector<std::pair<std::string, std::string>>{{"--seeds 0", "1 to 64"},
                                                        {"--seeds 1000000", "1 to 64"},
                                                        {"--batch 100000", "1 to 1024"},
                                                        {"--clips -1", "0 to 100000"},
                                                        {"--threads 100000", "0 to 256"},
                                                        {"--temperature 1e9", "0 to 2"},
                                                        {"--driven-seeds 99", "0 to 16"}}) {
    const testcli::Run r = testcli::flowstep(base + " " + option);
    INFO(option);
    CHECK(r.status == 1);
    CHECK(testcli::one_line_error(r));
    CHECK((r.out + r.err).find(range) != std::string::npos);
  }
}
