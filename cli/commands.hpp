#pragma once
/// The `hooke` subcommands. Each returns the process exit code: 0 ok, 1 failure (golden mismatch),
/// 2 bad input (usage, unreadable file, invalid scene), 3 a blow-up.
namespace hooke::cli {

int cmd_info(int argc, char** argv);
int cmd_run(int argc, char** argv);
int cmd_validate(int argc, char** argv);
int cmd_generate(int argc, char** argv);
int cmd_hash(int argc, char** argv);
int cmd_lessons(int argc, char** argv);
int cmd_expected(int argc, char** argv);

constexpr int kExitOk = 0, kExitFail = 1, kExitBadInput = 2, kExitUnstable = 3;

}  // namespace hooke::cli
