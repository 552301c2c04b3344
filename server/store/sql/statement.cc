// Copyright 2026 The hevsize Authors.
#include "server/store/sql/statement.h"

#include <sqlite3.h>

namespace hevsize::server::sql {

Statement::Statement(Connection& connection, std::string_view sql) : connection_(connection) {
  entry_ = connection_.Borrow(sql, &status_, &error_code_);
  if (entry_ != nullptr) stmt_ = entry_->second.stmt;
}

Statement::~Statement() {
  if (entry_ == nullptr) return;
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
  entry_->second.in_use = false;
}

void Statement::BindInt64(int index, std::int64_t value) {
  if (usable()) Check(sqlite3_bind_int64(stmt_, index, value));
}

void Statement::BindDouble(int index, double value) {
  if (usable()) Check(sqlite3_bind_double(stmt_, index, value));
}

void Statement::BindText(int index, std::string_view value) {
  if (!usable()) return;
  // A null pointer would bind NULL; an empty string must stay ''.
  Check(sqlite3_bind_text64(stmt_, index, value.empty() ? "" : value.data(), value.size(), SQLITE_TRANSIENT,
                            SQLITE_UTF8));
}

void Statement::BindBlob(int index, std::string_view value) {
  if (!usable()) return;
  Check(value.empty() ? sqlite3_bind_zeroblob(stmt_, index, 0)
                      : sqlite3_bind_blob64(stmt_, index, value.data(), value.size(), SQLITE_TRANSIENT));
}

void Statement::BindNull(int index) {
  if (usable()) Check(sqlite3_bind_null(stmt_, index));
}

bool Statement::Step() {
  if (!usable()) return false;
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  done_ = true;
  if (rc != SQLITE_DONE) Fail(rc);
  return false;
}

Status Statement::Run() {
  while (Step()) {
  }
  return status_;
}

std::int64_t Statement::ColumnInt64(int column) const { return sqlite3_column_int64(stmt_, column); }
int Statement::ColumnInt(int column) const { return sqlite3_column_int(stmt_, column); }
double Statement::ColumnDouble(int column) const { return sqlite3_column_double(stmt_, column); }
bool Statement::ColumnIsNull(int column) const { return sqlite3_column_type(stmt_, column) == SQLITE_NULL; }

std::string Statement::ColumnText(int column) const {
  const unsigned char* text = sqlite3_column_text(stmt_, column);  // before _bytes, as documented
  const int size = sqlite3_column_bytes(stmt_, column);
  return text == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(text), size);
}

std::string Statement::ColumnBlob(int column) const {
  const void* data = sqlite3_column_blob(stmt_, column);  // before _bytes, as documented
  const int size = sqlite3_column_bytes(stmt_, column);
  return data == nullptr ? std::string() : std::string(static_cast<const char*>(data), size);
}

ErrorKind Statement::error_kind() const {
  if (error_code_ == SQLITE_OK) return ErrorKind::kNone;
  if (error_code_ == SQLITE_CONSTRAINT_FOREIGNKEY) return ErrorKind::kForeignKey;
  switch (error_code_ & 0xff) {
    case SQLITE_CONSTRAINT: return ErrorKind::kConstraint;
    case SQLITE_NOTADB: return ErrorKind::kNotADatabase;
    case SQLITE_CORRUPT: return ErrorKind::kCorrupt;
    default: return ErrorKind::kOther;
  }
}

int Statement::changes() const { return sqlite3_changes(connection_.db_); }

void Statement::Check(int rc) {
  if (rc != SQLITE_OK) Fail(rc);
}

void Statement::Fail(int rc) {
  if (!status_.ok()) return;
  error_code_ = sqlite3_extended_errcode(connection_.db_);
  if ((error_code_ & 0xff) != (rc & 0xff)) error_code_ = rc;
  status_ = connection_.Error(error_code_, entry_->first);
}

}  // namespace hevsize::server::sql
