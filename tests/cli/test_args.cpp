// tools/cli/args.h and shared_options.h in process: options bound to the config structs (the
// struct's initializer is the default --help shows), both spellings of every name, decimal
// integers, the last of a repeated option winning, and every rejection a UsageError.
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "base/version.h"
#include "tools/cli/args.h"
#include "tools/cli/bench.h"
#include "tools/cli/shared_options.h"

namespace oanet::cli {
namespace {

// The options `oanet train` takes from shared_options.h, bound to |options| and |device|.
struct TrainLikeCommand {
  CLI::App app{"a command with the shared options", "oanet test"};
  TrainOptions options;
  backends::DeviceChoice device;

  TrainLikeCommand() {
    configure_command(app);
    add_device_option(app, device);
    add_compare_options(app, options);
    add_step_options(app, options);
    add_loss_options(app, options.loss);
    add_model_options(app, options.model);
    add_data_options(app, options.data);
  }
  bool parse(const Args& args) { return parse_command_line(app, args); }
};

// |parse| throws a UsageError whose message has every one of |parts|.
void expect_usage_error(const std::function<void()>& parse,
                        std::initializer_list<std::string> parts) {
  try {
    parse();
    ADD_FAILURE() << "no UsageError";
  } catch (const UsageError& e) {
    const std::string message = e.what();
    for (const std::string& part : parts)
      EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
  }
}

TEST(Args, BothSpellingsDocumentedOneFirst) {
  EXPECT_EQ(both_spellings("use_ratio"), "--use_ratio,--use-ratio");
  EXPECT_EQ(both_spellings("compare-cpu"), "--compare-cpu,--compare_cpu");
  EXPECT_EQ(both_spellings("loss_essential_init_iter"),
            "--loss_essential_init_iter,--loss-essential-init-iter");
  EXPECT_EQ(both_spellings("json"), "--json");
}

TEST(Args, EverySharedOptionTakesBothSpellings) {
  TrainLikeCommand underscores, dashes;
  ASSERT_TRUE(underscores.parse({"--net_channels", "16", "--use_ratio", "2", "--train_batch_size",
                                 "4", "--compare_cpu", "3", "--loss_essential_init_iter", "7",
                                 "--obj_geod_th", "2e-4", "--train_lr=0.5"}));
  ASSERT_TRUE(dashes.parse({"--net-channels", "16", "--use-ratio", "2", "--train-batch-size", "4",
                            "--compare-cpu", "3", "--loss-essential-init-iter", "7",
                            "--obj-geod-th", "2e-4", "--train-lr=0.5"}));
  for (const TrainOptions& o : {underscores.options, dashes.options}) {
    EXPECT_EQ(o.model.net_channels, 16);
    EXPECT_EQ(o.data.use_ratio, 2);
    EXPECT_EQ(o.batch_size, 4);
    EXPECT_EQ(o.compare_every, 3);
    EXPECT_EQ(o.loss.loss_essential_init_iter, 7);
    EXPECT_EQ(o.loss.obj_geod_th, 2e-4);
    EXPECT_EQ(o.adam.lr, 0.5);
  }
}

// demo's --channels, --batch, --lr, --steps and eval's --geod-th, before 0.2.0.
TEST(Args, OlderNamesStillWork) {
  TrainLikeCommand c;
  ASSERT_TRUE(c.parse({"--channels", "8", "--batch", "2", "--lr", "0.25", "--steps", "9",
                       "--geod-th", "3e-4"}));
  EXPECT_EQ(c.options.model.net_channels, 8);
  EXPECT_EQ(c.options.batch_size, 2);
  EXPECT_EQ(c.options.adam.lr, 0.25);
  EXPECT_EQ(c.options.iterations, 9);
  EXPECT_EQ(c.options.loss.obj_geod_th, 3e-4);
}

TEST(Args, NothingGivenLeavesTheStructDefaults) {
  TrainLikeCommand c;
  ASSERT_TRUE(c.parse({}));
  const TrainOptions defaults;
  EXPECT_EQ(c.options.model.net_channels, defaults.model.net_channels);
  EXPECT_EQ(c.options.batch_size, defaults.batch_size);
  EXPECT_EQ(c.options.adam.lr, defaults.adam.lr);
  EXPECT_EQ(c.options.loss.loss_essential_init_iter, defaults.loss.loss_essential_init_iter);
  EXPECT_EQ(c.device.name, "auto");
}

// --help shows the documented spelling only, with the value the bound member holds.
TEST(Args, HelpShowsOneSpellingAndTheBoundDefault) {
  TrainLikeCommand published;
  const std::string help = published.app.help();
  EXPECT_NE(help.find("--train_batch_size INT=32 "), std::string::npos) << help;
  EXPECT_NE(help.find("--train_lr FLOAT=0.001 "), std::string::npos) << help;
  EXPECT_NE(help.find("--net_channels INT=128 "), std::string::npos) << help;
  EXPECT_NE(help.find("--compare-cpu INT=0 "), std::string::npos) << help;
  for (const char* other : {"--train-batch-size", "--net-channels", "--compare_cpu", "--batch",
                            "--channels", "--geod-th"})
    EXPECT_EQ(help.find(other), std::string::npos) << other << " in " << help;

  CLI::App app("another command's defaults", "oanet test");
  configure_command(app);
  ModelConfig small;
  small.net_channels = 32;
  add_model_options(app, small);
  EXPECT_NE(app.help().find("--net_channels INT=32 "), std::string::npos) << app.help();
}

// CLI11 alone would read 010 as octal 8; the options have always been decimal.
TEST(Args, IntegersAreDecimal) {
  TrainLikeCommand c;
  ASSERT_TRUE(
      c.parse({"--net_channels", "010", "--train_batch_size", "+7", "--compare-cpu", "-0"}));
  EXPECT_EQ(c.options.model.net_channels, 10);
  EXPECT_EQ(c.options.batch_size, 7);
  EXPECT_EQ(c.options.compare_every, 0);
  for (const char* bad : {"0x10", "1e3", "12abc", "", "99999999999999999999"})
    EXPECT_THROW(TrainLikeCommand().parse({"--train_iter", bad}), UsageError) << bad;
  EXPECT_THROW(TrainLikeCommand().parse({"--net_channels", "99999999999"}), UsageError);  // > int
}

TEST(Args, TheLastOfARepeatedOptionWins) {
  TrainLikeCommand c;
  ASSERT_TRUE(c.parse({"--net_channels", "8", "--net-channels", "12"}));
  EXPECT_EQ(c.options.model.net_channels, 12);
}

TEST(Args, RejectionsAreUsageErrorsNamingTheCommandAndTheOption) {
  const auto parse = [](const Args& args) { return [args] { TrainLikeCommand().parse(args); }; };
  expect_usage_error(parse({"--net_channels", "abc"}), {"oanet test", "--net_channels", "abc"});
  expect_usage_error(parse({"--train_lr", "fast"}), {"--train_lr", "fast"});
  expect_usage_error(parse({"--no-such-option"}), {"--no-such-option"});
  expect_usage_error(parse({"--net_channels"}), {"--net_channels"});  // no value
  expect_usage_error(parse({"--device", "tpu"}), {"--device", "tpu"});
  expect_usage_error(parse({"stray"}), {"stray"});
}

TEST(Args, HelpAndVersionReturnFalse) {
  testing::internal::CaptureStdout();
  EXPECT_FALSE(TrainLikeCommand().parse({"--help"}));
  EXPECT_FALSE(TrainLikeCommand().parse({"-h"}));
  EXPECT_FALSE(TrainLikeCommand().parse({"--version"}));
  const std::string printed = testing::internal::GetCapturedStdout();
  EXPECT_NE(printed.find("Usage: oanet test"), std::string::npos) << printed;
  EXPECT_NE(printed.find(version_text() + "\n"), std::string::npos) << printed;
}

TEST(Args, AtLeastRejectsSmallerNumbersOnly) {
  CLI::App app("at_least", "oanet test");
  configure_command(app);
  int repeats = 1;
  add_option(app, "repeats", repeats, "")->check(at_least(1));
  EXPECT_TRUE(parse_command_line(app, {"--repeats", "3"}));
  EXPECT_EQ(repeats, 3);
  expect_usage_error([&] { parse_command_line(app, {"--repeats", "0"}); },
                     {"--repeats", "at least 1", "0"});
  EXPECT_THROW(parse_command_line(app, {"--repeats", "x"}), UsageError);
}

// `bench model --batches` is a comma-separated list, each entry a positive decimal integer.
TEST(Args, BenchModelBatchesAreAList) {
  CLI::App bench("bench", "oanet bench");
  configure_command(bench);
  BenchModelOptions options;
  add_bench_model_command(bench, options);
  ASSERT_TRUE(parse_command_line(bench, {"model", "--batches", "2,016", "--device=all"}));
  EXPECT_EQ(options.batches, (std::vector<std::int64_t>{2, 16}));
  EXPECT_EQ(options.device, "all");
  for (const char* bad : {"0", "1,x", "1,-2"}) {
    BenchModelOptions fresh;
    CLI::App again("bench", "oanet bench");
    configure_command(again);
    add_bench_model_command(again, fresh);
    EXPECT_THROW(parse_command_line(again, {"model", "--batches", bad}), UsageError) << bad;
  }
}

}  // namespace
}  // namespace oanet::cli
