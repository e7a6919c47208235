robohop_module(NAME queries
  SOURCES text_encoder.cc text_query.cc stuff.cc relational.cc relational_parser.cc answer.cc
  DEPS robohop_core robohop_planning robohop_llm robohop_localization_index
  TESTS text_query_test.cc stuff_test.cc relational_test.cc relational_parser_test.cc answer_test.cc)
