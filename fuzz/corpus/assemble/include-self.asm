 include "self"
