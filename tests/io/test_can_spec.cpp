// CAN interface specs that can never open are start-up errors, not retry loops.
#include <gtest/gtest.h>

#include <string>

#include "amr/io/can_transport.hpp"

namespace {

using amr::io::validateCanSpec;

TEST(CanSpec, WorkableSpecsPass) {
  EXPECT_TRUE(validateCanSpec("can0").empty());
  EXPECT_TRUE(validateCanSpec("vcan15").empty());
  EXPECT_TRUE(validateCanSpec("unix:/tmp/scout.sock").empty());
  EXPECT_TRUE(validateCanSpec("unix:" + std::string(107, 'a')).empty());  // sun_path holds 107
}

TEST(CanSpec, SpecsThatCanNeverOpenAreNamed) {
  for (const std::string& spec :
       {std::string(), std::string("unix:"), "unix:" + std::string(108, 'a'), std::string(16, 'c'),
        std::string("can/0")}) {
    const auto errors = validateCanSpec(spec);
    ASSERT_EQ(errors.size(), 1u) << "'" << spec << "'";
    EXPECT_NE(errors.front().find("'" + spec + "'"), std::string::npos) << errors.front();
  }
  EXPECT_NE(validateCanSpec("unix:").front().find("needs a socket path"), std::string::npos);
}

}  // namespace
