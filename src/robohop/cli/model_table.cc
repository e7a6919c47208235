// Model subcommands: query (open-vocabulary and relational CLIP
// queries of a map) and tokenize (CLIP BPE ids).
#include "robohop/cli/flags.h"
#include "robohop/cli/model_commands.h"
#include "robohop/cli/subcommand.h"

namespace robohop::cli {

std::vector<Subcommand> ModelSubcommands() {
  return {
      {"query",
       "Find map nodes by text with CLIP: \"sofa\", or relational \"the closest seat to the coffee shop\"",
       [](CLI::App& app, bool& json) {
         auto c = std::make_shared<QueryCommand>();
         app.add_option("map", c->map, "Map file (built with --clip-model)")->required();
         app.add_option("text", c->text, "What to find")->required();
         app.add_option("--clip-model", c->clip_model, "CLIP model folder (default: the one the map was built with)");
         AddDeviceFlag(app, c->device, "Device for the CLIP text encoder");
         // The request's options as declared (queries/answer.h): --top,
         // --candidates, --plain and its group llm (LlmOptions): --llm-url
         // (--llm), --llm-model, --llm-timeout-s (--llm-timeout),
         // --llm-api-key-env.
         QueryRequest& request = *c;
         AddDeclaredFlags(app, request,
                          {.aliases = {{"llm.url", "--llm"}, {"llm.timeout_s", "--llm-timeout"}}, .switches = {"plain"}});
         // The LLM client's own rules (LlmOptions::IsValid) name its fields.
         SetsField(app.get_option("--llm"), "LlmOptions.url");
         SetsField(app.get_option("--llm-model"), "LlmOptions.model");
         SetsField(app.get_option("--llm-timeout"), "LlmOptions.timeout_s");
         app.add_flag("--include-stuff", c->include_stuff, "Also match nodes the map flagged as stuff");
         app.add_option("--draw", c->draw_path, "Draw the matched segments to this PNG");
         // The CLIP index (localization/index.h IndexOptions): --index-method
         // (--index FACTORY), --index-nprobe (--nprobe), ...
         AddDeclaredFlags(app, c->index, {.prefix = "index"});
         return [c, &json] { return Emit(RunQuery(*c), json, FormatQuery); };
       }},
      {"tokenize", "Print CLIP BPE token ids of texts (start and end tokens included)",
       [](CLI::App& app, bool& json) {
         auto c = std::make_shared<TokenizeCommand>();
         app.add_option("texts", c->texts, "Texts")->required();
         app.add_option("--vocab", c->vocab, "bpe_simple_vocab_16e6.txt.gz");
         app.add_option("--clip-model", c->clip_model, "Or: a CLIP model folder holding the vocab");
         return [c, &json] { return Emit(RunTokenize(*c), json, FormatTokenize); };
       }},
  };
}

}  // namespace robohop::cli
