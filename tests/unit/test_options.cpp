// The options table rejects bad values with a message naming the option.
#include <gtest/gtest.h>

#include "pfsinter/params.hpp"

using namespace pfs;

namespace {

std::string error_of(const char* name, const char* value) {
  PetscOptionsClear(nullptr);
  PetscOptionsSetValue(nullptr, name, value);
  try {
    read_params(Options(pfsinter_option_table()));
  } catch (const InputError& e) {
    PetscOptionsClear(nullptr);
    return e.what();
  }
  PetscOptionsClear(nullptr);
  return "";
}

}  // namespace

TEST(Options, DefaultsAreValid) {
  PetscOptionsClear(nullptr);
  const Params p = read_params(Options(pfsinter_option_table()));
  EXPECT_EQ(p.run.scene, "two_particle");
  EXPECT_DOUBLE_EQ(p.model.eps, 0.4);
  EXPECT_DOUBLE_EQ(p.model.tau_gb, 100 * p.model.tau_s);
}

TEST(Options, BadValuesNameTheOption) {
  EXPECT_NE(error_of("-radius", "-3").find("-radius"), std::string::npos);
  EXPECT_NE(error_of("-radius", "-3").find("out of range"), std::string::npos);
  EXPECT_NE(error_of("-radius", "ten").find("not a finite number"), std::string::npos);
  EXPECT_NE(error_of("-dim", "4").find("-dim"), std::string::npos);
  EXPECT_NE(error_of("-dim", "2.5").find("not an integer"), std::string::npos);
  EXPECT_NE(error_of("-scene", "triangle").find("unknown value 'triangle'"), std::string::npos);
  EXPECT_NE(error_of("-tau_s", "nan").find("-tau_s"), std::string::npos);
  EXPECT_NE(error_of("-D_s", "-1").find("-D_s"), std::string::npos);
  EXPECT_EQ(error_of("-radius", "12"), "");
}

TEST(Options, HelpListsEveryOptionWithDefaultAndRange) {
  const Options o(pfsinter_option_table());
  const std::string h = o.help_text("pfsinter");
  for (const auto& s : o.table()) EXPECT_NE(h.find("-" + s.name + " <"), std::string::npos) << s.name;
  EXPECT_NE(h.find("default 0.08"), std::string::npos);
}
