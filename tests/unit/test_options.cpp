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

// N_max: 0 (from the scene) up to kMaxPhases; the dense layout's -slots is gone, and giving it
// is the one-line error of any option nobody reads.
TEST(Options, PhasesMaxAndNoSlots) {
  EXPECT_EQ(error_of("-phases_max", "6"), "");
  EXPECT_EQ(error_of("-phases_max", "0"), "");
  EXPECT_NE(error_of("-phases_max", "-1").find("option -phases_max = -1 is out of range"), std::string::npos)
      << error_of("-phases_max", "-1");
  EXPECT_NE(error_of("-phases_max", "33").find("option -phases_max"), std::string::npos);
  PetscOptionsClear(nullptr);
  PetscOptionsSetValue(nullptr, "-phases_max", "5");
  EXPECT_EQ(read_params(Options(pfsinter_option_table())).run.phases_max, 5);
  PetscOptionsClear(nullptr);
  for (const auto& spec : pfsinter_option_table()) EXPECT_NE(spec.name, "slots");
  PetscOptionsSetValue(nullptr, "-slots", "12");
  read_params(Options(pfsinter_option_table()));
  std::string what;
  try {
    check_unused_options();
  } catch (const InputError& e) {
    what = e.what();
  }
  PetscOptionsClear(nullptr);
  EXPECT_NE(what.find("unknown or unused option -slots"), std::string::npos) << what;
}

TEST(Options, HelpListsEveryOptionWithDefaultAndRange) {
  const Options o(pfsinter_option_table());
  const std::string h = o.help_text("pfsinter");
  for (const auto& s : o.table()) EXPECT_NE(h.find("-" + s.name + " <"), std::string::npos) << s.name;
  EXPECT_NE(h.find("default 0.08"), std::string::npos);
}

namespace {

// The error of read_params for options given as "-a 1 -b 2", or "" when they are accepted.
std::string error_of_all(const char* options) {
  PetscOptionsClear(nullptr);
  PetscOptionsInsertString(nullptr, options);
  std::string what;
  try {
    read_params(Options(pfsinter_option_table()));
  } catch (const InputError& e) {
    what = e.what();
  }
  PetscOptionsClear(nullptr);
  return what;
}

}  // namespace

TEST(Options, ConditionsSayWhenAnOptionApplies) {
  const RunContext ctx = {{"scene", "chain"}, {"model", "do"}, {"test_velocity", ""}};
  EXPECT_EQ(inapplicable("", ctx), "");
  EXPECT_EQ(inapplicable("scene=chain|block_chain", ctx), "");
  EXPECT_EQ(inapplicable("model=mdi", ctx), "with -model do (it applies with -model mdi)");
  EXPECT_EQ(inapplicable("model=advmu|mdi or test_velocity=*", ctx),
            "with -model do (it applies with -model advmu|mdi or -test_velocity)");
  const RunContext imposed = {{"model", "do"}, {"test_velocity", "1,0"}};
  EXPECT_EQ(inapplicable("model=advmu|mdi or test_velocity=*", imposed), "");
  EXPECT_EQ(inapplicable("test_velocity=*", ctx), "without -test_velocity (it applies with -test_velocity)");
  // A key the context lacks (the scheme) is documentation only.
  EXPECT_EQ(inapplicable("ts_type=arkimex", ctx), "");
  EXPECT_EQ(describe_when("ts_type=arkimex"), "-ts_type arkimex");
  EXPECT_THROW(inapplicable("model", ctx), std::logic_error);
}

TEST(Options, AnOptionWithoutEffectIsAnError) {
  EXPECT_EQ(error_of_all("-displacement linear"),
            "option -displacement has no effect with -model do (it applies with -model mdi)");
  EXPECT_EQ(error_of_all("-model mdi -displacement linear"), "");
  EXPECT_NE(error_of_all("-packing F").find("option -packing has no effect with -scene two_particle"),
            std::string::npos);
  EXPECT_NE(error_of_all("-n_particles 8").find("-n_particles has no effect"), std::string::npos);
  EXPECT_EQ(error_of_all("-scene block_chain -n_particles 8 -pore_radius 3"), "");
  EXPECT_NE(error_of_all("-scene planar -mu_init_scale 2").find("-mu_init_scale"), std::string::npos);
  EXPECT_NE(error_of_all("-model advmu -t_r 1").find("-t_r has no effect with -model advmu"), std::string::npos);
  EXPECT_EQ(error_of_all("-model advmu -p_ext 1 -kappa 10 -advection mc"), "");
  EXPECT_EQ(error_of_all("-test_velocity 1,0 -disp_limit 0.2"), "");
  EXPECT_NE(error_of_all("-test_velocity 1,0 -model mdi").find("-model has no effect"), std::string::npos);
  // PETSc prefixes follow the same rule; scheme options are shared by every -ts_type.
  EXPECT_EQ(error_of_all("-contact_ksp_rtol 1e-3"),
            "option -contact_ksp_rtol has no effect with -model do (it applies with -model mdi)");
  EXPECT_EQ(error_of_all("-model mdi -contact_ksp_rtol 1e-3"), "");
  EXPECT_EQ(error_of_all("-ksp_rtol 1e-3 -snes_rtol 1e-3 -imex_diffusion_factor 2"), "");
  // Values and the -allow_unused_options way out.
  EXPECT_EQ(error_of_all("-displacement linear -allow_unused_options true"), "");
  EXPECT_NE(error_of_all("-displacement qr").find("unknown value 'qr'"), std::string::npos);
}

TEST(Options, OutputOptions) {
  EXPECT_NE(error_of_all("-output_clear").find("-output_clear has no effect without -output"), std::string::npos);
  EXPECT_NE(error_of_all("-output o -restart o -output_clear").find("-output_clear"), std::string::npos);
  // -output with no value contradicts nothing: it is not "no output", it is an error.
  EXPECT_EQ(error_of("-output", ""), "option -output needs a value (output directory (created); "
                                     "without -output nothing is written)");
}

TEST(Options, NumbersForPeople) {
  EXPECT_EQ(format_number(5.0), "5");
  EXPECT_EQ(format_number(1048576), "1048576");
  EXPECT_EQ(format_number(1e9), "1e+09");
  EXPECT_EQ(format_number(0.02), "0.02");
  EXPECT_EQ(format_number(-1), "-1");
  EXPECT_EQ(format_number(1e300), "1e+300");
  EXPECT_EQ(count_of(1, "grain"), "1 grain");
  EXPECT_EQ(count_of(2, "phase"), "2 phases");
  const std::string h = Options(pfsinter_option_table()).help_text("pfsinter");
  EXPECT_NE(h.find("[0, 1048576]"), std::string::npos);  // -nx: was [0, 1.04858e+06]
  EXPECT_EQ(h.find("1.04858e+06"), std::string::npos);
}

TEST(Options, HelpIsGroupedAndSaysWhenOptionsApply) {
  const std::string h = pfsinter_help_text();
  size_t at = 0;
  for (const char* g : {"\nScene\n", "\nModel and grain motion\n", "\nMDi (-model mdi)\n",
                        "\nTime stepping\n", "\nOutput and restart\n", "\nTesting and checks\n",
                        "PETSc options that apply"}) {
    const size_t next = h.find(g);
    EXPECT_NE(next, std::string::npos) << g;
    EXPECT_GT(next, at) << g << " out of order";
    at = next;
  }
  EXPECT_NE(h.find("(only with -model mdi)"), std::string::npos);
  EXPECT_NE(h.find("-contact_*"), std::string::npos);
  for (const auto& s : pfsinter_option_table()) EXPECT_FALSE(s.group.empty()) << s.name;
  const std::string md = Options(pfsinter_option_table()).markdown();
  EXPECT_NE(md.find("## MDi (-model mdi)"), std::string::npos);
  EXPECT_NE(md.find("| `-displacement` | choice | `lsqr` | lsqr/linear/both |  | "), std::string::npos);
}
