# This was originally provided as an example message.
string data
