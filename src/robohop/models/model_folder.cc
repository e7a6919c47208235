// Filled by the models work (OpenModelFolder).
#include "robohop/models/model_folder.h"
