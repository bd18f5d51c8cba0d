/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* swap_fd(fd, path, &saved): puts the file behind path in place of the descriptor fd (the
 * original kept in saved); swap_fd(fd, NULL, &saved) puts it back. For fault injection in the
 * unit tests of the state directory: /dev/full in place of a file is a full disk (every write
 * fails with ENOSPC), /proc in place of a directory one where no file can be made. Include
 * after cmocka.h. */
#ifndef TEST_SWAP_FD_H
#define TEST_SWAP_FD_H

#include <fcntl.h>
#include <string.h>
#include <unistd.h>

static void swap_fd(int fd, const char *path, int *saved)
{
    if (path) {
        int nfd = open(path, O_CLOEXEC | (strcmp(path, "/dev/full") ? O_RDONLY : O_WRONLY));
        assert_true(nfd >= 0);
        *saved = dup(fd);
        assert_true(*saved >= 0);
        assert_int_equal(dup2(nfd, fd), fd);
        close(nfd);
    } else {
        assert_int_equal(dup2(*saved, fd), fd);
        close(*saved);
    }
}

#endif
