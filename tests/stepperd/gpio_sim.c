/*
 * gpio_sim.c - a gpio-sim chip through configfs and sysfs (see gpio_sim.h).
 */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "tests/stepperd/gpio_sim.h"

#define CONFIGFS "/sys/kernel/config/gpio-sim"

static int put(const char *path, const char *text)
{
	int fd = open(path, O_WRONLY | O_CLOEXEC);
	if (fd < 0)
		return -errno;
	ssize_t n = write(fd, text, strlen(text));
	int rc = n == (ssize_t)strlen(text) ? 0 : n < 0 ? -errno : -EIO;
	if (close(fd) < 0 && rc == 0)
		rc = -errno;
	return rc;
}

static int get(const char *path, char *buf, size_t len)
{
	int fd = open(path, O_RDONLY | O_CLOEXEC);
	if (fd < 0)
		return -errno;
	ssize_t n = read(fd, buf, len - 1);
	int rc = n < 0 ? -errno : 0;
	close(fd);
	if (rc)
		return rc;
	buf[n] = 0;
	buf[strcspn(buf, "\n")] = 0;
	return 0;
}

int gpio_sim_create(struct gpio_sim *s, unsigned nlines, char *err, size_t errlen)
{
	memset(s, 0, sizeof *s);
	struct stat st;
	if (stat(CONFIGFS, &st) < 0) {
		int e = errno;
		snprintf(err, errlen, "no gpio-sim here (%s: %s; as root: modprobe gpio-sim, "
			 "with configfs mounted on /sys/kernel/config)", CONFIGFS, strerror(e));
		return -e;
	}
	snprintf(s->dir, sizeof s->dir, CONFIGFS "/rtrig-test-%d", (int)getpid());
	char p[256], v[16];
	int rc = 0;
	const char *step = "creating the device";
	if (mkdir(s->dir, 0755) < 0) {
		rc = -errno;
		goto fail;
	}
	step = "creating its bank";
	snprintf(p, sizeof p, "%s/gpio-bank0", s->dir);
	if (mkdir(p, 0755) < 0) {
		rc = -errno;
		goto fail;
	}
	step = "setting num_lines";
	snprintf(p, sizeof p, "%s/gpio-bank0/num_lines", s->dir);
	snprintf(v, sizeof v, "%u", nlines);
	if ((rc = put(p, v)) < 0)
		goto fail;
	step = "bringing it live";
	snprintf(p, sizeof p, "%s/live", s->dir);
	if ((rc = put(p, "1")) < 0)
		goto fail;
	s->live = true;
	step = "reading its names";
	snprintf(p, sizeof p, "%s/dev_name", s->dir);
	if ((rc = get(p, s->dev_name, sizeof s->dev_name)) < 0)
		goto fail;
	snprintf(p, sizeof p, "%s/gpio-bank0/chip_name", s->dir);
	if ((rc = get(p, s->chip_name, sizeof s->chip_name)) < 0)
		goto fail;
	snprintf(s->chip_path, sizeof s->chip_path, "/dev/%s", s->chip_name);
	return 0;
fail:
	snprintf(err, errlen, "gpio-sim %s: %s: %s", s->dir, step, strerror(-rc));
	gpio_sim_destroy(s);
	return rc;
}

static void attr(const struct gpio_sim *s, unsigned line, const char *name, char *p, size_t n)
{
	snprintf(p, n, "/sys/devices/platform/%s/%s/sim_gpio%u/%s", s->dev_name, s->chip_name,
		 line, name);
}

int gpio_sim_value(const struct gpio_sim *s, unsigned line)
{
	char p[256], v[16];
	attr(s, line, "value", p, sizeof p);
	int rc = get(p, v, sizeof v);
	if (rc < 0)
		return rc;
	return v[0] == '1' ? 1 : v[0] == '0' ? 0 : -EPROTO;
}

int gpio_sim_pull(const struct gpio_sim *s, unsigned line, bool up)
{
	char p[256];
	attr(s, line, "pull", p, sizeof p);
	return put(p, up ? "pull-up" : "pull-down");
}

void gpio_sim_destroy(struct gpio_sim *s)
{
	if (!s->dir[0])
		return;
	char p[256];
	if (s->live) {
		snprintf(p, sizeof p, "%s/live", s->dir);
		put(p, "0");
		s->live = false;
	}
	snprintf(p, sizeof p, "%s/gpio-bank0", s->dir);
	rmdir(p);
	rmdir(s->dir);
	s->dir[0] = 0;
}
